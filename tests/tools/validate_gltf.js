// node validate_gltf.js FILE... — runs the Khronos glTF-Validator (npm package
// gltf-validator) on each file; prints the issue counts and every error or
// warning; exits 1 if any file has an error.
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');
(async () => {
  let bad = 0;
  for (const f of process.argv.slice(2)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), {
      uri: path.basename(f), maxIssues: 0,
      externalResourceFunction: () => Promise.reject(new Error('external resources are not loaded')),
    });
    const i = report.issues;
    console.log(`${path.basename(f)}: errors ${i.numErrors}, warnings ${i.numWarnings}, infos ${i.numInfos}, hints ${i.numHints}`);
    for (const m of i.messages)
      if (m.severity <= 1) console.log(`   ${m.severity === 0 ? 'ERROR' : 'warn '} ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (i.numErrors) bad++;
  }
  process.exit(bad ? 1 : 0);
})().catch((e) => { console.error(e); process.exit(2); });
