// ArduPilot's node-mavlink (npm, not our codec) as the ground station of a
// flight in the real-time simulation: scripts/fly-realtime --gcs runs
// mav-sim-world and inspection-mav, and this ground station alone flies it.
// It uploads a mission (take-off, two waypoints, no landing), starts it, holds
// it in the middle of a leg, resumes it and lands it, every one of those
// commands signed with the key scripts/provision-key made; before each, the
// same command unsigned, and after it the signed bytes replayed, are denied
// with COMMAND_ACK's reason (result_param2). Judged by the telemetry
// (armed, MISSION_ITEM_REACHED, landed and disarmed) and by the world's own
// truth.csv (the position held while held, landed at the last waypoint, no wall).
//   node node_gcs_flight_test.cjs BIN_DIR FLY_REALTIME PROVISION_KEY MISSION OUT_DIR
// (NODE_PATH: the node_modules holding node-mavlink). Exit 0 pass, 1 fail,
// 4 skipped: the world fell behind real time and the flight did not finish.
'use strict';
const crypto = require('crypto');
const fs = require('fs');
const path = require('path');
const { spawn, execFileSync } = require('child_process');
const { minimal, common } = require('node-mavlink');
const { createGroundStation, sleep } = require('./node_gcs_link.cjs');

const [binDir, flyRealtime, provisionKey, missionFile, out] = process.argv.slice(2);
const failures = [];
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
  return ok;
}

// COMMAND_ACK.result_param2 of a denied command (firmware::CommandDenial).
const DENIED_UNSIGNED = 2, DENIED_REPLAYED = 4;
// HEARTBEAT custom_mode: control::FlightPhase's value (firmware/ground_link/ground_link.hpp).
const ARMED_IDLE = 11, HOLDING = 12;
// The world's start, the waypoints (W: x north, y west, z up) and the bounds judged.
// B near the start, where the laser keeps the position down to the floor (landing at
// (3.2, 4.0) on the laser alone the estimate degraded below 0.9 m and the image
// descended blind, 2 of 2).
const START = [2.0, 2.0], A = [3.2, 3.4], B = [3.2, 1.8], HEIGHT = 1.0;
const HOLD_S = 5;              // how long the ground station holds the vehicle
const BRAKE_S = 1.5;           // from the hold's ACK to the hold judged: braking from the leg's speed
const HELD_XY_M = 0.2;         // while held: each truth row this close to the held position's mean
const HELD_Z_M = 0.15;
const LANDED_FROM_B_M = 0.3;

// The key: provisioned from a passphrase by the documented command, and
// derived here as a ground station derives it (SHA-256 of the passphrase).
const passphrase = 'inspection-mav node test passphrase';
const keyFile = path.join(out, 'gcs.key');
execFileSync('bash', [provisionKey, keyFile], { input: `${passphrase}\n`, stdio: ['pipe', 'ignore', 'inherit'] });
const key = crypto.createHash('sha256').update(passphrase, 'utf8').digest();

const gs = createGroundStation(key, {
  onMessage: (name, data) => { if (name === 'STATUSTEXT') console.log(`     vehicle says: ${data.text}`); },
});
const { seen, signed, unsigned, until, all, last } = gs;
const armed = () => { const h = last('HEARTBEAT'); return h !== undefined && (h.baseMode & minimal.MavModeFlag.SAFETY_ARMED) !== 0; };

function commandLong(id, p1, p7 = 0) {
  const c = new common.CommandLong();
  c.targetSystem = 1;
  c.targetComponent = 1;
  c.command = id;
  c._param1 = p1;
  c._param7 = p7;
  return c;
}
// The next COMMAND_ACK for `id` after `from` acks.
async function ackAfter(from, id, what) {
  await until(() => all('COMMAND_ACK').slice(from).some((a) => a.command === id), 3000, `the COMMAND_ACK of ${what}`);
  return all('COMMAND_ACK').slice(from).find((a) => a.command === id);
}
// A flight-changing command as an attacker and the operator would send it:
// unsigned first (denied), then signed (the result), then the signed bytes
// again (denied as replayed). Returns the time of the signed one. A signed
// one the flight rejects for now (TEMPORARILY_REJECTED: a preflight check
// not passed yet) is sent again each second, up to 10 times.
async function command(id, p1, what, p7 = 0) {
  let n = all('COMMAND_ACK').length;
  await unsigned(commandLong(id, p1, p7));
  const u = await ackAfter(n, id, `the unsigned ${what}`);
  check(u.result === common.MavResult.DENIED && u.resultParam2 === DENIED_UNSIGNED,
        `the unsigned ${what} is denied, reason unsigned (result ${u.result}, reason ${u.resultParam2})`);
  let s = null, sentAt = 0, copy = null;
  for (let attempt = 0; attempt < 10; ++attempt) {
    if (attempt > 0) await sleep(1000);
    n = all('COMMAND_ACK').length;
    await signed(commandLong(id, p1, p7));
    sentAt = Date.now();
    copy = gs.lastFrame;
    s = await ackAfter(n, id, `the signed ${what}`);
    if (s.result !== common.MavResult.TEMPORARILY_REJECTED) break;
  }
  check(s.result === common.MavResult.ACCEPTED, `the signed ${what} is accepted (result ${s.result})`);
  n = all('COMMAND_ACK').length;
  await gs.sendRaw(copy);
  const r = await ackAfter(n, id, `the replayed ${what}`);
  check(r.result === common.MavResult.DENIED && r.resultParam2 === DENIED_REPLAYED,
        `the replayed ${what} is denied, reason replayed (result ${r.result}, reason ${r.resultParam2})`);
  return sentAt;
}

async function upload() {
  const ned = (p) => [Math.round(p[0] * 1e4), Math.round(-p[1] * 1e4)];  // W -> NED, metres x 1e4
  const items = [
    { command: common.MavCmd.NAV_TAKEOFF, xy: ned(START), z: -HEIGHT },
    { command: common.MavCmd.DO_CHANGE_SPEED, xy: [0, 0], z: 0, param2: 0.5 },
    { command: common.MavCmd.NAV_WAYPOINT, xy: ned(A), z: -HEIGHT, param1: 1 },
    { command: common.MavCmd.NAV_WAYPOINT, xy: ned(B), z: -HEIGHT },
  ];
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
    it.command = items[seq].command;
    it.autocontinue = 1;
    it.param1 = items[seq].param1 || 0;
    it.param2 = items[seq].param2 || 0;
    it.x = items[seq].xy[0];
    it.y = items[seq].xy[1];
    it.z = items[seq].z;
    await signed(it);
  }
  await until(() => all('MISSION_ACK').length > 0, 4000, 'MISSION_ACK');
  return all('MISSION_ACK')[0].type === common.MavMissionResult.ACCEPTED;
}

// truth.csv (t,x,y,z,yaw,on_ground,motors_on,wall_contacts) and the wall clock at its t = 0.
function readTruth() {
  const log = fs.readFileSync(path.join(out, 'world.log'), 'utf8');
  const m = log.match(/time 0 is unix ([0-9.]+) s/);
  const rows = fs.readFileSync(path.join(out, 'truth.csv'), 'utf8').trim().split('\n').slice(1)
    .map((l) => l.split(',').map(Number));
  return { t0: m ? Number(m[1]) : NaN, rows };
}
function worldLateMs() {
  try {
    const m = fs.readFileSync(path.join(out, 'world.log'), 'utf8').match(/max lateness ([0-9.]+) ms/);
    return m ? Number(m[1]) : 0;
  } catch (e) { return 0; }
}

async function main() {
  const port = await gs.bind();
  const fly = spawn('bash', [flyRealtime, missionFile, '--gcs', String(port), '--gcs-key', keyFile, '--no-start',
    '--seed', '3', '--start', `${START[0]},${START[1]},0`, '--timeout', '100', '--out', out],
  { env: { ...process.env, MAV_BIN: binDir }, stdio: ['ignore', 'ignore', 'pipe'] });
  let flyErr = '';
  fly.stderr.on('data', (d) => { flyErr += d; });
  let flyCode = null;
  const flyExited = new Promise((r) => fly.on('exit', (code) => { flyCode = code; r(code); }));
  let heartbeat = null;
  let tHold = 0, tResume = 0, finished = false;
  const t0 = Date.now();
  try {
    await until(() => seen.HEARTBEAT > 0 && gs.vehicle, 30000, "the image's heartbeat");
    heartbeat = setInterval(() => { gs.heartbeat(); }, 1000);
    await gs.heartbeat();
    await until(() => seen.LOCAL_POSITION_NED > 0 && seen.ATTITUDE > 0, 10000, 'the position and attitude');
    check(!armed(), 'the vehicle is disarmed before the start');

    check(await upload(), 'the signed upload (take-off, speed, waypoints A and B) is accepted');
    // QGroundControl's buttons: arm (idle on the floor), take-off (param7 NaN: the mission's height),
    // and from the hold over the take-off point, mission start.
    await command(common.MavCmd.COMPONENT_ARM_DISARM, 1, 'arm');
    await until(armed, 15000, 'a HEARTBEAT saying armed');
    check(true, 'the vehicle arms on the signed arm');
    await until(() => { const h = last('HEARTBEAT'); return h && h.customMode === ARMED_IDLE; }, 10000,
      'the armed idle (custom mode)');
    check(last('EXTENDED_SYS_STATE').landedState === common.MavLandedState.ON_GROUND, 'armed idle is on the ground');
    const landedFrom = all('EXTENDED_SYS_STATE').length;
    await command(common.MavCmd.NAV_TAKEOFF, 0, 'take-off', NaN);
    await until(() => all('EXTENDED_SYS_STATE').slice(landedFrom).some((x) => x.landedState === common.MavLandedState.IN_AIR),
      20000, 'EXTENDED_SYS_STATE in the air after the take-off');
    check(all('EXTENDED_SYS_STATE').slice(landedFrom).some((x) => x.landedState === common.MavLandedState.TAKEOFF),
      'EXTENDED_SYS_STATE said taking off, then in the air');
    check(last('HEARTBEAT').customMode === HOLDING, 'holding over the take-off point after the climb');
    await sleep(1000);
    await command(common.MavCmd.MISSION_START, 0, 'mission start');
    await until(() => all('MISSION_ITEM_REACHED').some((r) => r.seq === 2), 40000, 'MISSION_ITEM_REACHED of waypoint A (item 2)');
    check(true, 'waypoint A reached (MISSION_ITEM_REACHED 2)');
    // Half a metre into the leg from A to B, then hold.
    await until(() => {
      const p = last('LOCAL_POSITION_NED');
      return p && Math.hypot(p.x - A[0], -p.y - A[1]) > 0.5;
    }, 15000, 'the leg to B under way');
    tHold = await command(common.MavCmd.DO_PAUSE_CONTINUE, 0, 'hold (pause)');
    await sleep(HOLD_S * 1000);
    check(!all('MISSION_ITEM_REACHED').some((r) => r.seq === 3), 'B is not reached while held');
    tResume = await command(common.MavCmd.DO_PAUSE_CONTINUE, 1, 'resume (continue)');
    await until(() => all('MISSION_ITEM_REACHED').some((r) => r.seq === 3), 20000, 'MISSION_ITEM_REACHED of waypoint B (item 3)');
    check(true, 'waypoint B reached after the resume (MISSION_ITEM_REACHED 3)');
    await sleep(1000);  // the mission ends holding at B: the ground station lands it
    await command(common.MavCmd.NAV_LAND, 0, 'land');
    await until(() => !armed(), 30000, 'a HEARTBEAT saying disarmed');
    check(true, 'the vehicle disarms after the landing');
    const ext = last('EXTENDED_SYS_STATE');
    check(ext && ext.landedState === common.MavLandedState.ON_GROUND, 'EXTENDED_SYS_STATE says on the ground');
    finished = true;
    const code = await Promise.race([flyExited, sleep(30000).then(() => 'still running')]);
    check(code === 0, `the image exits 0 once landed (scripts/fly-realtime status ${code})`);
  } catch (e) {
    check(false, e.message);
  } finally {
    if (heartbeat) clearInterval(heartbeat);
    if (flyCode === null) {
      fly.kill('SIGTERM');
      await flyExited;
    }
  }

  // The world's truth.
  try {
    const { t0: w0, rows } = readTruth();
    check(Number.isFinite(w0), "world.log gives truth.csv's time 0 on the wall clock");
    if (finished && Number.isFinite(w0)) {
      const from = tHold / 1000 - w0 + BRAKE_S, to = tResume / 1000 - w0;
      const held = rows.filter((r) => r[0] >= from && r[0] <= to);
      const mean = [1, 2, 3].map((k) => held.reduce((s, r) => s + r[k], 0) / held.length);
      const dxy = Math.max(...held.map((r) => Math.hypot(r[1] - mean[0], r[2] - mean[1])));
      const dz = Math.max(...held.map((r) => Math.abs(r[3] - mean[2])));
      console.log(`     held ${held.length} truth rows from t ${from.toFixed(1)} to ${to.toFixed(1)} s at `
                  + `(${mean.map((v) => v.toFixed(2)).join(', ')}): within ${dxy.toFixed(3)} m across, ${dz.toFixed(3)} m up and down`);
      check(held.length >= 10 * (HOLD_S - BRAKE_S) - 2, `the hold covers ${held.length} truth rows`);
      check(dxy < HELD_XY_M && dz < HELD_Z_M, `the position is held within ${HELD_XY_M} m (x, y) and ${HELD_Z_M} m (z) while held`);
      const fromA = Math.hypot(mean[0] - A[0], mean[1] - A[1]), toB = Math.hypot(mean[0] - B[0], mean[1] - B[1]);
      check(fromA > 0.3 && toB > 0.3 && fromA + toB < Math.hypot(B[0] - A[0], B[1] - A[1]) + 0.2,
            `it held on the leg, ${fromA.toFixed(2)} m past A and ${toB.toFixed(2)} m short of B`);
    }
    const zmax = Math.max(...rows.map((r) => r[3]));
    const end = rows[rows.length - 1];
    const fromB = Math.hypot(end[1] - B[0], end[2] - B[1]);
    console.log(`     truth: ${rows.length} rows, max height ${zmax.toFixed(2)} m, ended ${fromB.toFixed(2)} m from B, `
                + `on_ground ${end[5]} motors_on ${end[6]} wall contacts ${end[7]}`);
    check(zmax > 0.7, `it took off (max height ${zmax.toFixed(2)} m)`);
    check(end[5] === 1 && end[6] === 0, 'it ended on the floor, motors off');
    check(fromB < LANDED_FROM_B_M, `it landed within ${LANDED_FROM_B_M} m of B (${fromB.toFixed(2)} m)`);
    check(end[7] === 0, 'no wall touched');
  } catch (e) {
    check(false, `the world's truth: ${e.message}`);
  }
  // The tracker across the processes: the world's fixes reached the image's link and its fusion.
  try {
    const world = fs.readFileSync(path.join(out, 'world.log'), 'utf8');
    const image = fs.readFileSync(path.join(out, 'inspection-mav.log'), 'utf8');
    const sent = Number((world.match(/tracker fixes to \S+: (\d+) sent/) || [])[1] || 0);
    const took = Number((image.match(/ground link: .*?, (\d+) fixes/) || [])[1] || 0);
    const used = [...image.matchAll(/tracker \S+ \((\d+) used\)/g)].map((m) => Number(m[1])).pop() || 0;
    console.log(`     tracker: the world sent ${sent} fixes, the image's link took ${took}, its fusion used ${used}`);
    check(sent > 50 && took > 0.9 * sent && used > 0.5 * took, 'the tracker\'s fixes cross to the image and are fused');
    // The image has the key: it takes only signed fixes, so these came signed by the world's tracker station.
    const refused = image.match(/fixes refused (\d+) unsigned, (\d+) bad signature/);
    check(refused && Number(refused[1]) === 0 && Number(refused[2]) === 0,
          `the keyed image refused none of the tracker station's signed fixes (${refused ? refused[0] : 'no count in its log'})`);
    const abs = all('ESTIMATOR_STATUS').some((e) => (e.flags & common.EstimatorStatusFlags.POS_HORIZ_ABS) !== 0);
    check(abs, 'ESTIMATOR_STATUS says the horizontal position is absolute (the tracker in use)');
  } catch (e) {
    check(false, `the tracker's counts: ${e.message}`);
  }
  const texts = all('STATUSTEXT').map((t) => t.text);
  check(texts.some((t) => t.includes('denied: unsigned')) && texts.some((t) => t.includes('denied: replayed')),
        'STATUSTEXT says which copies were denied unsigned and which replayed');
  check(gs.crcErrors === 0 && gs.badSignatures === 0,
        `node-mavlink takes every frame (${gs.crcErrors} CRC errors, ${gs.badSignatures} bad signatures)`);
  console.log(`real time ${((Date.now() - t0) / 1000).toFixed(1)} s; seen: ${JSON.stringify(seen)}`);
  gs.close();
  if (failures.length && !finished && worldLateMs() > 25) {
    console.log(`SKIP: the world fell ${worldLateMs()} ms behind real time (the machine is overloaded); the flight did not finish`);
    process.exit(4);
  }
  if (failures.length) {
    console.log('--- scripts/fly-realtime (the image and the world)');
    console.log(flyErr);
  }
  process.exit(failures.length ? 1 : 0);
}
main();
