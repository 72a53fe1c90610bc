#!/usr/bin/env node
// Converts the Stanford bunny from the npm package `bunny` (1.0.1, public domain,
// by Mikola Lysenko; data from the Stanford 3D Scanning Repository) to assets/bunny.obj.
//
// Usage (once, from the repository root):
//   npm pack bunny@1.0.1 && tar xzf bunny-1.0.1.tgz
//   node assets/bunny_to_obj.js package/index.js > assets/bunny.obj
//
// The package exports `positions` (array of [x, y, z]) and `cells` (array of
// [i, j, k], 0-based, counter-clockwise seen from outside). OBJ indices are 1-based.
'use strict';
const path = require('path');
const src = process.argv[2] || 'package/index.js';
const bunny = require(path.resolve(src));
const out = [];
out.push('# Stanford bunny, from the npm package bunny@1.0.1 (public domain).');
out.push('# Converted by assets/bunny_to_obj.js; ' + bunny.positions.length + ' vertices, ' + bunny.cells.length + ' triangles.');
out.push('o bunny');
for (const p of bunny.positions) out.push('v ' + p.join(' '));
for (const c of bunny.cells) out.push('f ' + c.map((i) => i + 1).join(' '));
process.stdout.write(out.join('\n') + '\n');
