// Bundles the page (src/app.js, uPlot and the styles) into OUT/app.js and OUT/app.css with
// esbuild: node build.js [OUT] (default dist/). NODE_PATH may name the node_modules to use
// (CMake runs npm ci in the build tree).
'use strict';
const path = require('path');
const esbuild = require('esbuild');
const out = path.resolve(process.argv[2] || path.join(__dirname, 'dist'));
esbuild.buildSync({
  entryPoints: [path.join(__dirname, 'src', 'app.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['chrome100', 'firefox100', 'safari15'],
  outfile: path.join(out, 'app.js'),
  nodePaths: (process.env.NODE_PATH || '').split(path.delimiter).filter(Boolean),
  logLevel: 'warning',
  legalComments: 'inline',
});
