// Writes Parquet files from a JSON table spec (aura-eval export lerobot, docs/recording.md
// "Export"). The C++ exporter hands every table here; this script only turns columns into
// Apache Arrow tables and Arrow tables into Parquet (parquet-wasm, SNAPPY compressed).
//
// Usage: node write_parquet.mjs SPEC.json
// SPEC: {"tables": [{"path": "out/data/chunk-000/file-000.parquet",
//                    "metadata": {"key": "text", ...},  (optional: the Arrow schema's and the file's key-value metadata)
//                    "columns": [{"name": "...", "type": T, "size": n?, "values": [...]}]}]}
// T: int64 | float32 | float64 | string | list<float32> | list<float64> | list<int64> | list<string>.
// A "size" on a list type makes it a fixed-size list (Arrow FixedSizeList) of that size.
// Exit codes: 0 written, 2 bad spec (message names table and column), 3 a package missing.
import { readFileSync, writeFileSync, mkdirSync, renameSync } from 'node:fs';
import { dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));

async function load(name) {
  try {
    return await import(name);
  } catch (error) {
    process.stderr.write(`write_parquet: the npm package ${name} is not installed in ${here} ` +
      `(${error.code ?? error.message}): run scripts/setup.sh, or: cd ${here} && npm ci\n`);
    process.exit(3);
  }
}

const arrow = await load('apache-arrow');
const parquet = await load('parquet-wasm');

function fail(where, what) {
  process.stderr.write(`write_parquet: ${where}: ${what}\n`);
  process.exit(2);
}

const scalarTypes = {
  int64: () => new arrow.Int64(),
  float32: () => new arrow.Float32(),
  float64: () => new arrow.Float64(),
  string: () => new arrow.Utf8(),
};

// "list<T>" nests: list<list<list<float64>>> is LeRobot's (3, 1, 1) image stats.
function arrowType(type, size, where) {
  const list = /^list<(.+)>$/.exec(type);
  if (!list) {
    if (!scalarTypes[type]) fail(where, `type "${type}" is not one of int64, float32, float64, string, list<...>`);
    return scalarTypes[type]();
  }
  const child = new arrow.Field('element', arrowType(list[1], undefined, where), true);
  if (size === undefined) return new arrow.List(child);
  if (!Number.isInteger(size) || size <= 0) fail(where, `size ${size} is not a positive integer`);
  return new arrow.FixedSizeList(size, child);
}

function convert(value, type, size, where) {
  if (type instanceof arrow.Int64) {
    if (!Number.isInteger(value)) fail(where, `${JSON.stringify(value)} is not an integer`);
    return BigInt(value);
  }
  if (type instanceof arrow.Float32 || type instanceof arrow.Float64) {
    if (typeof value !== 'number') fail(where, `${JSON.stringify(value)} is not a number`);
    return value;
  }
  if (type instanceof arrow.Utf8) {
    if (typeof value !== 'string') fail(where, `${JSON.stringify(value)} is not a string`);
    return value;
  }
  if (!Array.isArray(value)) fail(where, `${JSON.stringify(value)} is not a list`);
  if (size !== undefined && value.length !== size) fail(where, `${value.length} items, expected ${size}`);
  return value.map((v) => convert(v, type.children[0].type, undefined, where));
}

function toVector(column, type, where, rows) {
  if (!Array.isArray(column.values)) fail(where, 'values is not an array');
  if (column.values.length !== rows) fail(where, `${column.values.length} values, the table's first column has ${rows}`);
  const values = column.values.map((v, i) => convert(v, type, column.size, `${where} row ${i}`));
  return arrow.vectorFromArray(values, type);
}

function writeTable(spec, index) {
  const where = `tables[${index}] (${spec.path ?? 'no path'})`;
  if (typeof spec.path !== 'string') fail(where, 'path is not a string');
  if (!Array.isArray(spec.columns) || spec.columns.length === 0) fail(where, 'columns is not a non-empty array');
  const rows = spec.columns[0].values?.length ?? 0;
  const fields = [];
  const vectors = {};
  for (const column of spec.columns) {
    const at = `${where} column "${column.name}"`;
    const type = arrowType(column.type, column.size, at);
    vectors[column.name] = toVector(column, type, at, rows);
    fields.push(new arrow.Field(column.name, vectors[column.name].type, false));
  }
  const metadata = new Map(Object.entries(spec.metadata ?? {}));
  const schema = new arrow.Schema(fields, metadata);
  const data = arrow.makeData({
    type: new arrow.Struct(fields), length: rows, nullCount: 0,
    children: spec.columns.map((c) => vectors[c.name].data[0]),
  });
  const table = new arrow.Table(schema, new arrow.RecordBatch(schema, data));
  const wasmTable = parquet.Table.fromIPCStream(arrow.tableToIPC(table, 'stream'));
  // The metadata goes into the file's key-value metadata too, where pyarrow looks for "pandas".
  const properties = new parquet.WriterPropertiesBuilder().setCompression(parquet.Compression.SNAPPY)
    .setKeyValueMetadata(metadata).setCreatedBy('aura-eval export lerobot (parquet-wasm)').build();
  const bytes = parquet.writeParquet(wasmTable, properties);
  mkdirSync(dirname(spec.path), { recursive: true });
  writeFileSync(spec.path + '.tmp', bytes);
  renameSync(spec.path + '.tmp', spec.path);
}

if (process.argv.length !== 3) fail('usage', 'node write_parquet.mjs SPEC.json');
let spec;
try {
  spec = JSON.parse(readFileSync(process.argv[2], 'utf8'));
} catch (error) {
  fail(process.argv[2], `cannot read the spec: ${error.message}`);
}
if (!Array.isArray(spec.tables)) fail(process.argv[2], 'tables is not an array');
spec.tables.forEach(writeTable);
