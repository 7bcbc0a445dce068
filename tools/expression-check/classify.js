// Reads rendered faces with an expression classifier trained on photographs of people:
// face-api's FaceExpressionNet (@vladmandic/face-api, MIT; its weights ship in the npm
// package), on TensorFlow.js's WebAssembly backend, so it needs no GPU and no network.
//
//   node classify.js FACE.png [...]      one JSON object per image on stdout:
//   {"file": ..., "mean": {"neutral": p, "happy": p, ...}, "wins": {...}, "crops": 9}
//
// The classifier wants a face box as its detector would give it for a photograph (brows to
// chin). A rendered mask on a plain background is not what its detector was trained on, so
// the box comes from the render itself: the bounding box of the pixels that differ from the
// background (the top-left pixel), from 15, 20 or 25% of its height down to the chin, at
// 0.9, 1.0 and 1.1 times that size, 0.85 as wide as tall. `mean` averages the seven class
// probabilities over the nine crops; `wins` counts the crops each class tops, so one lucky
// crop cannot carry a verdict.
'use strict';
const fs = require('fs');
const path = require('path');
const tf = require('@tensorflow/tfjs');
require('@tensorflow/tfjs-backend-wasm');
const faceapi = require('@vladmandic/face-api/dist/face-api.node-wasm.js');
const { PNG } = require('pngjs');

const TOPS = [0.15, 0.2, 0.25];
const SCALES = [0.9, 1.0, 1.1];
const ASPECT = 0.85;

function faceBox(png) {
  const { width: w, height: h, data } = png;
  const bg = [data[0], data[1], data[2]];
  let x0 = w, x1 = -1, y0 = h, y1 = -1;
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      const i = 4 * (y * w + x);
      const d = Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]);
      if (d > 30) {
        x0 = Math.min(x0, x); x1 = Math.max(x1, x);
        y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
    }
  }
  if (x1 < 0) throw new Error('no face: every pixel is the background colour');
  return { x0, x1, y0, y1 };
}

async function classify(file) {
  const png = PNG.sync.read(fs.readFileSync(file));
  const { width: w, height: h } = png;
  const rgb = new Uint8Array(w * h * 3);
  for (let i = 0; i < w * h; i++) {
    rgb[3 * i] = png.data[4 * i];
    rgb[3 * i + 1] = png.data[4 * i + 1];
    rgb[3 * i + 2] = png.data[4 * i + 2];
  }
  const image = tf.tensor3d(rgb, [h, w, 3], 'int32');
  const b = faceBox(png);
  const height = b.y1 - b.y0;
  const cx = (b.x0 + b.x1) / 2;
  const crops = [];
  for (const top of TOPS) {
    for (const scale of SCALES) {
      const bh = (1 - top) * height * scale;
      const by = b.y0 + top * height + ((1 - scale) * (1 - top) * height) / 2;
      const bw = bh * ASPECT;
      const y = Math.max(0, Math.round(by));
      const x = Math.max(0, Math.round(cx - bw / 2));
      const crop = image.slice([y, x, 0], [Math.min(h - y, Math.round(bh)), Math.min(w - x, Math.round(bw)), 3]);
      crops.push(await faceapi.nets.faceExpressionNet.predictExpressions(crop));
      crop.dispose();
    }
  }
  image.dispose();
  const classes = Object.keys(crops[0]).filter((k) => typeof crops[0][k] === 'number');
  const mean = {};
  const wins = {};
  for (const k of classes) {
    mean[k] = Number((crops.reduce((a, c) => a + c[k], 0) / crops.length).toFixed(4));
    wins[k] = crops.filter((c) => classes.every((j) => c[j] <= c[k])).length;
  }
  return { file, mean, wins, crops: crops.length };
}

async function main() {
  const files = process.argv.slice(2);
  if (!files.length) {
    console.error('usage: node classify.js FACE.png [...]');
    process.exit(2);
  }
  await tf.setBackend('wasm');
  await tf.ready();
  const model = path.join(path.dirname(require.resolve('@vladmandic/face-api/package.json')), 'model');
  await faceapi.nets.faceExpressionNet.loadFromDisk(model);
  for (const f of files) console.log(JSON.stringify(await classify(f)));
}

main().catch((e) => {
  console.error(`classify.js: ${e.message}`);
  process.exit(1);
});
