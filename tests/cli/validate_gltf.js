// Runs the Khronos glTF-Validator (npm package gltf-validator) on one file.
// Usage: node validate_gltf.js PATH/TO/gltf-validator FILE.glb
// Prints the issue counts and every error; exits 1 when the report has errors, 2 on failure.
'use strict';
const fs = require('fs');
const path = require('path');
const [validatorDir, file] = process.argv.slice(2);
if (!validatorDir || !file) {
  console.error('usage: node validate_gltf.js VALIDATOR_DIR FILE');
  process.exit(2);
}
const validator = require(path.resolve(validatorDir));
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 0,
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) => err ? reject(err.toString()) : resolve(data));
  }),
}).then((report) => {
  const i = report.issues;
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints ` +
              `(validator ${report.validatorVersion})`);
  for (const m of i.messages) {
    if (m.severity <= 1) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer || ''}: ${m.message}`);
  }
  process.exit(i.numErrors > 0 ? 1 : 0);
}).catch((e) => { console.error(`validator failed on ${file}: ${e}`); process.exit(2); });
