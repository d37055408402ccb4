// Validates a .glb with the Khronos glTF-Validator (npm gltf-validator) and prints its report's counts
// and first messages as JSON; exits 1 if it found errors.
//   node validate_gltf.js <path to node_modules/gltf-validator> <file.glb>
const fs = require('fs');
const validator = require(process.argv[2]);
const bytes = new Uint8Array(fs.readFileSync(process.argv[3]));
validator.validateBytes(bytes).then(
    (report) => {
      const issues = report.issues;
      console.log(JSON.stringify({errors: issues.numErrors, warnings: issues.numWarnings,
                                  messages: issues.messages.slice(0, 20)}));
      process.exit(issues.numErrors === 0 ? 0 : 1);
    },
    (error) => {
      console.error(`validate_gltf.js: ${error}`);
      process.exit(2);
    });
