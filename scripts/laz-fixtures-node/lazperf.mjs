// laz-perf (npm, the reference LAZ decoder) as make.mjs and decode.mjs use it.
// Decodes every point of `file` with laz-perf's LASZip: { out: the records, n, len }.
import fs from 'node:fs';
export function lazPerfDecode(L, file) {
  const data = fs.readFileSync(file);
  const p = L._malloc(data.length); L.HEAPU8.set(data, p);
  const z = new L.LASZip(); z.open(p, data.length);
  const n = z.getCount(), len = z.getPointLength();
  const out = Buffer.alloc(n * len); const pp = L._malloc(len);
  for (let i = 0; i < n; i++) { z.getPoint(pp); out.set(L.HEAPU8.subarray(pp, pp + len), i * len); }
  L._free(pp); z.delete(); L._free(p);
  return { out, n, len };
}
