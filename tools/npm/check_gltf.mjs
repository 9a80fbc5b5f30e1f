// Validates a .gltf with the Khronos glTF-Validator (npm gltf-validator), loading the files it
// references from its folder, and checks that the lvst extension is listed in extensionsUsed.
// Prints the validator's counts and messages as one JSON line; exits 1 on any error.
// Usage: node check_gltf.mjs FILE.gltf EXTENSION
import { readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import validator from 'gltf-validator';

const [file, extension] = process.argv.slice(2);
const folder = dirname(file);
const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
  uri: file,
  externalResourceFunction: (uri) =>
    new Promise((resolve, reject) => {
      try {
        resolve(new Uint8Array(readFileSync(join(folder, decodeURIComponent(uri)))));
      } catch (e) {
        reject(e.toString());
      }
    }),
});
const used = report.info ? report.info.extensionsUsed || [] : [];
console.log(JSON.stringify({
  errors: report.issues.numErrors, warnings: report.issues.numWarnings,
  infos: report.issues.numInfos, extensionsUsed: used,
  messages: report.issues.messages.map((m) => `${m.severity} ${m.code} ${m.pointer || ''}: ${m.message}`),
}));
if (report.issues.numErrors > 0) process.exit(1);
if (!used.includes(extension)) {
  console.error(`${extension} is not in extensionsUsed`);
  process.exit(1);
}
