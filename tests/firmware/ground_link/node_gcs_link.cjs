// The ground station's side of the node-mavlink tests (node_gcs_test.cjs,
// node_gcs_flight_test.cjs): a UDP socket that learns the vehicle's address
// from its first datagram, node-mavlink's splitter and parser on what comes
// in (each frame's signature checked against the key), and senders of
// signed, unsigned and raw frames as system 255, component 190.
'use strict';
const dgram = require('dgram');
const { PassThrough, Writable } = require('stream');
const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common, send, sendSigned,
} = require('node-mavlink');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function createGroundStation(key, { onMessage } = {}) {
  const socket = dgram.createSocket('udp4');
  const gs = {
    socket,
    vehicle: null,       // the image's address, learnt from its first datagram
    seen: {},            // message name -> count
    got: [],             // decoded messages, in order: { name, data, sysid }
    crcErrors: 0,        // frames node-mavlink's splitter refused: a wrong CRC_EXTRA or layout of ours
    badSignatures: 0,    // signed frames whose signature does not verify with the key
    unsignedFrames: 0,
    lastFrame: null,     // the bytes of the last frame sent (to replay it)
  };
  const rx = new PassThrough();
  rx.pipe(new MavLinkPacketSplitter({}, { onCrcError: () => { ++gs.crcErrors; } }))
    .pipe(new MavLinkPacketParser())
    .on('data', (packet) => {
      const clazz = REGISTRY[packet.header.msgid];
      if (!clazz) return;
      if (!packet.signature) ++gs.unsignedFrames;
      else if (!packet.signature.matches(key)) ++gs.badSignatures;
      const data = packet.protocol.data(packet.payload, clazz);
      gs.seen[clazz.MSG_NAME] = (gs.seen[clazz.MSG_NAME] || 0) + 1;
      gs.got.push({ name: clazz.MSG_NAME, data, sysid: packet.header.sysid });
      if (onMessage) onMessage(clazz.MSG_NAME, data);
    });
  socket.on('message', (msg, rinfo) => {
    if (!gs.vehicle) gs.vehicle = rinfo;
    rx.write(msg);
  });
  // node-mavlink writes to a stream: this one sends each frame as a datagram (and keeps its bytes).
  const tx = new Writable({
    write(chunk, enc, done) {
      gs.lastFrame = Buffer.from(chunk);
      socket.send(chunk, gs.vehicle.port, gs.vehicle.address, done);
    },
  });
  // Signed frames need a timestamp that grows per stream: node-mavlink's is in milliseconds.
  let lastStamp = 0;
  const stamp = () => {
    lastStamp = Math.max(Date.now(), lastStamp + 1);
    return lastStamp;
  };
  gs.bind = () => new Promise((r) => socket.bind(0, '127.0.0.1', () => r(socket.address().port)));
  gs.signed = (m) => sendSigned(tx, m, key, 1, 255, 190, stamp());
  gs.unsigned = (m) => send(tx, m, new MavLinkProtocolV2(255, 190));
  gs.sendRaw = (bytes) => new Promise((r) => socket.send(bytes, gs.vehicle.port, gs.vehicle.address, r));
  gs.all = (name) => gs.got.filter((g) => g.name === name).map((g) => g.data);
  gs.last = (name) => { const a = gs.all(name); return a[a.length - 1]; };
  gs.until = async (cond, ms, what) => {
    const t0 = Date.now();
    while (!cond()) {
      if (Date.now() - t0 > ms) throw new Error(`timed out after ${ms / 1000} s waiting for ${what}`);
      await sleep(10);
    }
  };
  gs.heartbeat = () => {
    const hb = new minimal.Heartbeat();
    hb.type = minimal.MavType.GCS;
    hb.autopilot = minimal.MavAutopilot.INVALID;
    return gs.unsigned(hb);
  };
  gs.close = () => socket.close();
  return gs;
}

module.exports = { createGroundStation, sleep };
