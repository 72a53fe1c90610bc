// Runs the Khronos glTF validator on each file named on the command line (.glb, or
// .gltf with its buffers beside it) and prints one JSON line per file:
// {file, errors, warnings, infos, hints, messages (the first 5)}. Exits 1 when any file has an error
// or a warning (the export must be clean), 2 when a file cannot be read or parsed.
import fs from "node:fs";
import path from "node:path";
import validator from "gltf-validator";

let failed = false;
for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  let report;
  try {
    report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 50,
      externalResourceFunction: (uri) =>
        fs.promises
          .readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)))
          .then((b) => new Uint8Array(b)),
    });
  } catch (e) {
    console.error(`${file}: the validator could not read it: ${e}`);
    process.exit(2);
  }
  const issues = report.issues;
  const messages = issues.messages.slice(0, 5).map((m) => `${m.severity} ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  console.log(
    JSON.stringify({
      file,
      validator: report.validatorVersion,
      errors: issues.numErrors,
      warnings: issues.numWarnings,
      infos: issues.numInfos,
      hints: issues.numHints,
      messages,
    })
  );
  if (issues.numErrors > 0 || issues.numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
