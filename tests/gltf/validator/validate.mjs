// Runs the Khronos glTF-Validator on each file named on the command line and
// prints one JSON line per file: its error, warning, info and hint counts and
// the error and warning messages. tests/gltf_validator.rs reads the lines.
// Install the validator first: npm ci --prefix tests/gltf/validator
import { readFile } from "node:fs/promises";
import { dirname, join } from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");

for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: file,
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      readFile(join(dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  const issues = report.issues;
  console.log(
    JSON.stringify({
      file,
      errors: issues.numErrors,
      warnings: issues.numWarnings,
      infos: issues.numInfos,
      hints: issues.numHints,
      messages: issues.messages
        .filter((m) => m.severity <= 1)
        .map((m) => `${m.code} ${m.pointer ?? ""}: ${m.message}`),
      info: issues.messages.filter((m) => m.severity > 1).map((m) => `${m.code} ${m.pointer ?? ""}: ${m.message}`),
    }),
  );
}
