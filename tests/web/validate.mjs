// Runs the Khronos glTF-Validator on files dmc wrote and fails if any has an
// error, or an error or warning code its input did not have.
//   node validate.mjs OUTPUT.glb [INPUT.glb]   (exit 0 ok, 1 issues)
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const modules = process.env.DMC_NODE_MODULES || path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../viewer-sample/node_modules');
const validator = await import(path.join(modules, 'gltf-validator/module.mjs'));

async function report(file) {
  const data = new Uint8Array(fs.readFileSync(file));
  const dir = path.dirname(file);
  const r = await validator.validateBytes(data, {
    maxIssues: 10000,
    uri: path.basename(file),
    externalResourceFunction: (uri) => Promise.resolve(new Uint8Array(fs.readFileSync(path.join(dir, decodeURIComponent(uri))))),
  });
  return r.issues;
}

const [output, input] = process.argv.slice(2);
const out = await report(output);
const codes = (issues, severity) => new Set(issues.messages.filter((m) => m.severity === severity).map((m) => m.code));
let bad = [];
if (input) {
  const inp = await report(input);
  for (const sev of [0, 1]) {
    const before = codes(inp, sev);
    for (const m of out.messages) if (m.severity === sev && !before.has(m.code)) bad.push(m);
  }
  if (out.numErrors > inp.numErrors) bad.push({ code: 'MORE_ERRORS', message: `${out.numErrors} errors, input had ${inp.numErrors}` });
} else {
  bad = out.messages.filter((m) => m.severity <= 1);
}
console.log(`${output}: ${out.numErrors} errors, ${out.numWarnings} warnings, ${out.numInfos} infos`);
for (const m of bad.slice(0, 20)) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''} ${m.message}`);
process.exit(bad.length ? 1 : 0);
