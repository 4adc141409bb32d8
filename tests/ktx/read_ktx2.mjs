// Reads a KTX 2.0 file with ktx-parse (an independent reader, github.com/donmccurdy/KTX-Parse)
// and prints what it found as JSON, for tests/cli/test_ktx2.cpp:  node read_ktx2.mjs FILE
import { read } from 'ktx-parse';
import { readFileSync } from 'fs';
const c = read(new Uint8Array(readFileSync(process.argv[2])));
const out = {vkFormat: c.vkFormat, typeSize: c.typeSize, pixelWidth: c.pixelWidth, pixelHeight: c.pixelHeight,
  pixelDepth: c.pixelDepth, layerCount: c.layerCount, faceCount: c.faceCount, levelCount: c.levels.length,
  supercompressionScheme: c.supercompressionScheme,
  levels: c.levels.map(l => ({bytes: l.levelData.byteLength, uncompressed: l.uncompressedByteLength})),
  dfd: c.dataFormatDescriptor, keyValue: c.keyValue};
console.log(JSON.stringify(out, (k, v) => v instanceof Uint8Array ? Array.from(v) : v, 1));
