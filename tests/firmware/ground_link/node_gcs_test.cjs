// ArduPilot's node-mavlink (npm, not our codec) as the ground station of the
// flight image: it decodes the image's telemetry and checks its signatures,
// reads the parameters, uploads a mission and downloads it back, and sends
// commands signed (accepted), unsigned and replayed (denied).
//   node node_gcs_test.cjs INSPECTION_MAV   (NODE_PATH: the node_modules holding node-mavlink)
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { spawn } = require('child_process');
const { common } = require('node-mavlink');
const { createGroundStation } = require('./node_gcs_link.cjs');

const image = process.argv[2];
const failures = [];
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
}

// The vehicle key, as scripts/provision-key writes it: 32 bytes in hex, mode 0600.
const key = Buffer.alloc(32);
for (let i = 0; i < 32; ++i) key[i] = 0x30 + i;
const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'mav-node-gcs-'));
const keyFile = path.join(dir, 'key');
fs.writeFileSync(keyFile, key.toString('hex') + '\n', { mode: 0o600 });

const gs = createGroundStation(key);
const { seen, got, signed, unsigned, until, all } = gs;

async function main() {
  const port = await gs.bind();
  const proc = spawn(image, ['--no-realtime', '--no-devices', '--status-period', '0', '--run-for', '25',
    '--gcs', `udp:127.0.0.1:${port}`, '--gcs-key', keyFile], { stdio: ['ignore', 'ignore', 'pipe'] });
  let stderr = '';
  proc.stderr.on('data', (d) => { stderr += d; });
  const exited = new Promise((r) => proc.on('exit', (code) => r(code)));
  try {
    await until(() => seen.HEARTBEAT > 0 && gs.vehicle, 10000, "the image's heartbeat");
    await gs.heartbeat();
    await until(() => seen.ATTITUDE > 0 && seen.SYS_STATUS > 0 && seen.ESTIMATOR_STATUS > 0, 5000, 'telemetry');
    check(got.every((g) => g.sysid === 1), 'every frame comes from system 1');

    // The parameters, as a ground station reads them at start-up.
    const list = new common.ParamRequestList();
    list.targetSystem = 1;
    list.targetComponent = 1;
    await unsigned(list);
    await until(() => all('PARAM_VALUE').length > 0 && all('PARAM_VALUE').length >= all('PARAM_VALUE')[0].paramCount,
                5000, 'the parameter list');
    const params = Object.fromEntries(all('PARAM_VALUE').map((p) => [p.paramId, p]));
    check(params.BAT_CELLS && params.BAT_CELLS.paramValue === 3, 'BAT_CELLS reads 3 (the built-in pelican.yaml)');
    check(params.SR_ATTITUDE && params.SR_ATTITUDE.paramValue === 10, 'SR_ATTITUDE reads 10 Hz');
    const set = new common.ParamSet();
    set.targetSystem = 1;
    set.targetComponent = 1;
    set.paramId = 'SR_ATTITUDE';
    set.paramValue = 5;
    set.paramType = common.MavParamType.REAL32;
    const before = all('PARAM_VALUE').length;
    await signed(set);
    await until(() => all('PARAM_VALUE').length > before, 3000, "the set's answer");
    check(all('PARAM_VALUE').slice(-1)[0].paramValue === 5, 'a signed PARAM_SET of SR_ATTITUDE is answered with 5');

    // A mission: take-off, one waypoint (local NED, x and y in 1e-4 m), land.
    const items = [[common.MavCmd.NAV_TAKEOFF, 0, 0, -1.5], [common.MavCmd.NAV_WAYPOINT, 40000, -30000, -1.5],
      [common.MavCmd.NAV_LAND, 40000, -30000, 0]];
    const count = new common.MissionCount();
    count.targetSystem = 1;
    count.targetComponent = 1;
    count.count = items.length;
    await signed(count);
    for (let seq = 0; seq < items.length; ++seq) {
      await until(() => all('MISSION_REQUEST_INT').some((r) => r.seq === seq), 4000, `MISSION_REQUEST_INT ${seq}`);
      const it = new common.MissionItemInt();
      it.targetSystem = 1;
      it.targetComponent = 1;
      it.seq = seq;
      it.frame = common.MavFrame.LOCAL_NED;
      it.command = items[seq][0];
      it.autocontinue = 1;
      it.x = items[seq][1];
      it.y = items[seq][2];
      it.z = items[seq][3];
      await signed(it);
    }
    await until(() => all('MISSION_ACK').length > 0, 4000, 'MISSION_ACK');
    check(all('MISSION_ACK')[0].type === common.MavMissionResult.ACCEPTED, 'the signed upload is accepted');
    const down = new common.MissionRequestList();
    down.targetSystem = 1;
    down.targetComponent = 1;
    await unsigned(down);
    await until(() => all('MISSION_COUNT').length > 0, 4000, 'MISSION_COUNT');
    const n = all('MISSION_COUNT')[0].count;
    for (let seq = 0; seq < n; ++seq) {
      const req = new common.MissionRequestInt();
      req.targetSystem = 1;
      req.targetComponent = 1;
      req.seq = seq;
      await unsigned(req);
      await until(() => all('MISSION_ITEM_INT').some((i) => i.seq === seq), 4000, `MISSION_ITEM_INT ${seq}`);
    }
    const back = all('MISSION_ITEM_INT');
    const wp = back.find((i) => i.command === common.MavCmd.NAV_WAYPOINT);
    check(wp && wp.x === 40000 && wp.y === -30000, 'the download carries the waypoint uploaded');

    // Commands: signed accepted; the same bytes again (a replay) and an unsigned one denied.
    const cmd = (id, p1) => {
      const c = new common.CommandLong();
      c.targetSystem = 1;
      c.targetComponent = 1;
      c.command = id;
      c._param1 = p1;
      return c;
    };
    await signed(cmd(common.MavCmd.DO_PAUSE_CONTINUE, 0));
    const replay = gs.lastFrame;
    await until(() => all('COMMAND_ACK').length >= 1, 3000, 'the first COMMAND_ACK');
    await gs.sendRaw(replay);
    await until(() => all('COMMAND_ACK').length >= 2, 3000, "the replay's COMMAND_ACK");
    await unsigned(cmd(common.MavCmd.NAV_LAND, 0));
    await until(() => all('COMMAND_ACK').length >= 3, 3000, "the unsigned command's COMMAND_ACK");
    const acks = all('COMMAND_ACK');
    check(acks[0].command === common.MavCmd.DO_PAUSE_CONTINUE && acks[0].result !== common.MavResult.DENIED,
          'a signed pause is not denied (the flight answers it)');
    check(acks[1].result === common.MavResult.DENIED, 'the replayed copy is denied');
    check(acks[2].command === common.MavCmd.NAV_LAND && acks[2].result === common.MavResult.DENIED,
          'the unsigned land is denied');
    const texts = all('STATUSTEXT').map((t) => t.text);
    check(texts.some((t) => t.includes('denied: unsigned')), 'a STATUSTEXT says the unsigned one was denied');

    check(gs.crcErrors === 0, `node-mavlink's splitter takes every frame of the image (${gs.crcErrors} CRC errors)`);
    check(gs.badSignatures === 0, `every signed frame of the image verifies with node-mavlink (${gs.badSignatures} bad)`);
    check(gs.unsignedFrames === 0, `the image signs all it sends with the key (${gs.unsignedFrames} unsigned)`);
  } catch (e) {
    check(false, e.message);
  } finally {
    proc.kill('SIGTERM');
    const code = await exited;
    check(code === 0, `the image exits 0 (got ${code})`);
    if (failures.length) console.log(stderr);
    gs.close();
    fs.rmSync(dir, { recursive: true, force: true });
  }
  console.log(`seen: ${JSON.stringify(seen)}`);
  process.exit(failures.length ? 1 : 0);
}
main();
