// Validate a glTF 2.0 file with the Khronos glTF validator and print its report as JSON.
// Usage: node tests/node/validate.mjs FILE.gltf   (external resources are read beside it)
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

const file = process.argv[2];
if (!file) {
  console.error("usage: node validate.mjs FILE.gltf");
  process.exit(2);
}
const bytes = new Uint8Array(await readFile(file));
const report = await validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 100,
  externalResourceFunction: (uri) =>
    readFile(path.join(path.dirname(file), decodeURIComponent(uri))).then(
      (data) => new Uint8Array(data),
    ),
});
process.stdout.write(JSON.stringify(report) + "\n");
