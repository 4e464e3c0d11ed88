// Strict JSON check of coopnav's reports: JSON.parse refuses what JSON forbids (nan, NaN, Infinity,
// trailing commas, bare words), so a file that passes is JSON to any reader.
//   node strict_json.cjs FILE [--lines] [--schema sim] [--null PATH]... [--number PATH]...
// --lines: every non-empty line is its own JSON value (the services' --json output);
// --schema sim: the keys and types docs/sim.md lists for summary.json;
// --null PATH / --number PATH: that value (a.b.0 for arrays) is null (a non-finite number) / a number.
'use strict';
const fs = require('fs');

const args = process.argv.slice(2);
const file = args.shift();
const opts = {lines: false, schema: null, nulls: [], numbers: []};
while (args.length) {
  const a = args.shift();
  if (a === '--lines') opts.lines = true;
  else if (a === '--schema') opts.schema = args.shift();
  else if (a === '--null') opts.nulls.push(args.shift());
  else if (a === '--number') opts.numbers.push(args.shift());
  else throw new Error(`unknown argument ${a}`);
}

const fail = (msg) => {
  console.error(`strict_json: ${file}: ${msg}`);
  process.exit(1);
};

const text = fs.readFileSync(file, 'utf8');
let values;
try {
  values = opts.lines ? text.split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l)) : [JSON.parse(text)];
} catch (e) {
  fail(`not strict JSON: ${e.message}`);
}
if (values.length === 0) fail('no JSON value');

const at = (v, path) => path.split('.').reduce((o, k) => (o === undefined || o === null ? undefined : o[k]), v);
const type = (v) => (v === null ? 'null' : Array.isArray(v) ? 'array' : typeof v);

// summary.json of coopnav sim / coopnav paper (docs/sim.md, "summary.json").
const triple = 'triple';  // [x, y, z], each a number or null
const errors = {acc_bias_mps2: triple, gyro_bias_radps: triple, att_deg: triple};
const filter = {
  rms: errors, max: errors, rms_spread: errors, max_spread: errors,
  mean_final_nees_biases: 'number|null',
  consistency: {from_s: 'number', bias_anees: 'object', attitude_anees: 'object', cooperative_nis: 'object',
                gnss_nis: 'object'},
  fused_total: {cooperative: 'number', pseudorange: 'number', magnetometer: 'number'},
  rejected_total: {cooperative: 'number', pseudorange: 'number', magnetometer: 'number'},
  cdgnss_baselines: {fixed: 'number', float: 'number', dropped: 'number'},
  camera: {frames: 'number', measured: 'number', missed: 'number', pixel_rms_px: 'number|null',
           pixel_nees: 'number|null', los_rms_deg: 'number|null'},
  rejected_by_reason: 'object',
};
const schemas = {
  sim: {
    schema: 'string', scenario: 'string', description: 'string', runs: 'number', fidelity: 'string',
    duration_s: 'number', rms_from_s: 'number', first_seed: 'number', wall_time_s: 'number',
    coop: filter, nocoop: filter,
  },
};

function check(v, shape, path) {
  if (shape === triple) {
    if (!Array.isArray(v) || v.length !== 3 || !v.every((x) => x === null || typeof x === 'number'))
      fail(`${path}: ${JSON.stringify(v)} is not [x, y, z] of numbers or null`);
    return;
  }
  if (typeof shape === 'string') {
    if (!shape.split('|').includes(type(v))) fail(`${path}: ${type(v)}, expected ${shape}`);
    return;
  }
  if (type(v) !== 'object') fail(`${path}: ${type(v)}, expected an object`);
  for (const [k, s] of Object.entries(shape)) {
    if (!(k in v)) fail(`${path}.${k}: missing`);
    check(v[k], s, `${path}.${k}`);
  }
}

for (const v of values) {
  if (opts.schema) check(v, schemas[opts.schema], opts.schema);
}
const last = values[values.length - 1];
for (const p of opts.nulls) if (at(last, p) !== null) fail(`${p}: ${JSON.stringify(at(last, p))}, expected null`);
for (const p of opts.numbers)
  if (typeof at(last, p) !== 'number' || !Number.isFinite(at(last, p))) fail(`${p}: ${JSON.stringify(at(last, p))}, expected a number`);
console.log(`strict_json: ${file}: ${values.length} JSON value(s) parse strictly`);
