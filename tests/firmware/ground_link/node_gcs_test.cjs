// ArduPilot's node-mavlink (npm, not our codec) as the ground station of the
// flight image: it decodes the image's telemetry and checks its signatures,
// reads the parameters, uploads a mission and downloads it back, and sends
// commands signed (accepted), unsigned and replayed (denied).
//   node node_gcs_test.cjs INSPECTION_MAV   (NODE_PATH: the node_modules holding node-mavlink)
'use strict';
const dgram = require('dgram');
const fs = require('fs');
const os = require('os');
const path = require('path');
const { spawn } = require('child_process');
const { PassThrough, Writable } = require('stream');
const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common, send, sendSigned,
} = require('node-mavlink');

const image = process.argv[2];
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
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

const socket = dgram.createSocket('udp4');
let vehicle = null;  // the image's address, learnt from its first datagram
const rx = new PassThrough();
let crcErrors = 0;  // frames node-mavlink's splitter refused: a wrong CRC_EXTRA or layout of ours
const packets = rx.pipe(new MavLinkPacketSplitter({}, { onCrcError: () => { ++crcErrors; } })).pipe(new MavLinkPacketParser());
socket.on('message', (msg, rinfo) => {
  if (!vehicle) vehicle = rinfo;
  rx.write(msg);
});
// node-mavlink writes to a stream: this one sends each frame as a datagram (and keeps its bytes).
let lastFrame = null;
const tx = new Writable({
  write(chunk, enc, done) {
    lastFrame = Buffer.from(chunk);
    socket.send(chunk, vehicle.port, vehicle.address, done);
  },
});
// Signed frames need a timestamp that grows per stream: node-mavlink's is in milliseconds.
let lastStamp = 0;
function stamp() {
  lastStamp = Math.max(Date.now(), lastStamp + 1);
  return lastStamp;
}
const signed = (m) => sendSigned(tx, m, key, 1, 255, 190, stamp());
const unsigned = (m) => send(tx, m, new MavLinkProtocolV2(255, 190));

const seen = {};      // message name -> count
const got = [];       // decoded messages, in order
let badSignatures = 0, unsignedFrames = 0;
packets.on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return;
  if (!packet.signature) ++unsignedFrames;
  else if (!packet.signature.matches(key)) ++badSignatures;
  const data = packet.protocol.data(packet.payload, clazz);
  seen[clazz.MSG_NAME] = (seen[clazz.MSG_NAME] || 0) + 1;
  got.push({ name: clazz.MSG_NAME, data, sysid: packet.header.sysid });
});

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(cond, ms, what) {
  const t0 = Date.now();
  while (!cond()) {
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}`);
    await sleep(10);
  }
}
const all = (name) => got.filter((g) => g.name === name).map((g) => g.data);

async function main() {
  await new Promise((r) => socket.bind(0, '127.0.0.1', r));
  const port = socket.address().port;
  const proc = spawn(image, ['--no-realtime', '--no-devices', '--status-period', '0', '--run-for', '25',
    '--gcs', `udp:127.0.0.1:${port}`, '--gcs-key', keyFile], { stdio: ['ignore', 'ignore', 'pipe'] });
  let stderr = '';
  proc.stderr.on('data', (d) => { stderr += d; });
  const exited = new Promise((r) => proc.on('exit', (code) => r(code)));
  try {
    await until(() => seen.HEARTBEAT > 0 && vehicle, 10000, "the image's heartbeat");
    const hb = new minimal.Heartbeat();
    hb.type = minimal.MavType.GCS;
    hb.autopilot = minimal.MavAutopilot.INVALID;
    await unsigned(hb);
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
    const replay = lastFrame;
    await until(() => all('COMMAND_ACK').length >= 1, 3000, 'the first COMMAND_ACK');
    await new Promise((r) => socket.send(replay, vehicle.port, vehicle.address, r));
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

    check(crcErrors === 0, `node-mavlink's splitter takes every frame of the image (${crcErrors} CRC errors)`);
    check(badSignatures === 0, `every signed frame of the image verifies with node-mavlink (${badSignatures} bad)`);
    check(unsignedFrames === 0, `the image signs all it sends with the key (${unsignedFrames} unsigned)`);
  } catch (e) {
    check(false, e.message);
  } finally {
    proc.kill('SIGTERM');
    const code = await exited;
    check(code === 0, `the image exits 0 (got ${code})`);
    if (failures.length) console.log(stderr);
    socket.close();
    fs.rmSync(dir, { recursive: true, force: true });
  }
  console.log(`seen: ${JSON.stringify(seen)}`);
  process.exit(failures.length ? 1 : 0);
}
main();
