// Bundles src/replay.js (the 3-D replay page's viewer) and three.js into one minified IIFE.
// Usage: node build.mjs OUT_FILE   (CMake runs it into the build directory; nothing is fetched)
import { build } from 'esbuild';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const out = process.argv[2];
if (!out) {
  console.error('usage: node build.mjs OUT_FILE');
  process.exit(2);
}
const here = path.dirname(fileURLToPath(import.meta.url));
await build({
  entryPoints: [path.join(here, 'src', 'replay.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: 'es2020',
  charset: 'ascii',      // the bundle is embedded as C++ string literals: ASCII only
  legalComments: 'eof',  // three.js's MIT licence notice stays in the bundle
  outfile: out,
  logLevel: 'warning',
});
