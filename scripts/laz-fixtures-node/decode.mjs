// Usage: node decode.mjs FIXTURE_DIR IN.laz OUT.bin
// Decodes IN.laz with laz-perf (installed in FIXTURE_DIR/node_modules by scripts/laz-fixtures)
// and writes its point records to OUT.bin: tests/apps/test_cli_laz.cpp checks terramap's LAZ
// output with it.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { lazPerfDecode } from './lazperf.mjs';

const [dir, input, output] = process.argv.slice(2);
if (!dir || !input || !output) {
  console.error('usage: node decode.mjs FIXTURE_DIR IN.laz OUT.bin');
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(dir), 'node_modules', 'x.js'));
const { createLazPerf } = require('laz-perf');
const L = await createLazPerf();
fs.writeFileSync(output, lazPerfDecode(L, input).out);
