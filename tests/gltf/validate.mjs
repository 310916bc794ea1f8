// SPDX-License-Identifier: Apache-2.0
// The Khronos glTF-Validator on each file given: fails on any error or warning, printing them.
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const require = createRequire(path.join(process.env.NODE_PATH, "x.js"));
const validator = require("gltf-validator");
let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))))),
  });
  const { numErrors, numWarnings, numInfos, numHints } = report.issues;
  console.log(`${path.basename(file)}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints`);
  for (const m of report.issues.messages) if (m.severity <= 1) console.log(`  ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  if (numErrors || numWarnings) failed = true;
}
process.exit(failed ? 1 : 0);
