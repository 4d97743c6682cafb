// aura-eval export lerobot, read back with hyparquet (a Parquet reader independent of the
// writer, parquet-wasm) and ffprobe/ffmpeg, and checked against the episode's own files:
// frame counts (episode, data rows, video frames), timestamps = frame_index / fps, the
// states and actions, the intervention labels, stats recomputed from the data read back,
// info.json's totals and paths; then bad inputs, each a clear error naming what is missing.
//
// Usage: node check_export.mjs AURA_EVAL AURA_HOST|- TASK_DIR WORK_DIR
// Exit 0 all checks passed, 1 a check failed, 77 hyparquet not installed (skipped).
import { spawn, spawnSync } from 'node:child_process';
import { cpSync, existsSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

let hyparquet;
try {
  hyparquet = await import('hyparquet');
} catch {
  console.log('SKIP: hyparquet not installed here: run scripts/setup.sh');
  process.exit(77);
}

const [auraEval, auraHost, taskDir, work] = process.argv.slice(2);
let failures = 0;
function check(ok, what) {
  if (!ok) failures++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}
const near = (a, b, tol) => Math.abs(a - b) <= tol * Math.max(1, Math.abs(b));
const run = (exe, args, env = {}) =>
  spawnSync(exe, args, { encoding: 'utf8', env: { ...process.env, ...env }, maxBuffer: 1 << 26 });

async function readParquet(file) {
  const bytes = readFileSync(file);
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length);
  return hyparquet.parquetReadObjects({ file: buffer });
}

function probeFrames(file) {
  const r = run('ffprobe', ['-v', 'error', '-count_frames', '-select_streams', 'v:0', '-show_entries',
    'stream=nb_read_frames,width,height', '-of', 'json', file]);
  if (r.status !== 0) throw new Error(`ffprobe ${file}: ${r.stderr}`);
  const s = JSON.parse(r.stdout).streams[0];
  return { frames: Number(s.nb_read_frames), width: s.width, height: s.height };
}

// Per-channel mean/min/max of the decoded video (ffmpeg, rgb24, streamed), values in [0, 1].
function videoChannelStats(file) {
  return new Promise((resolve, reject) => {
    const ff = spawn('ffmpeg', ['-v', 'error', '-i', file, '-f', 'rawvideo', '-pix_fmt', 'rgb24', '-']);
    const sum = [0, 0, 0], lo = [255, 255, 255], hi = [0, 0, 0];
    let n = 0, phase = 0;
    ff.stdout.on('data', (px) => {
      for (let i = 0; i < px.length; i++) {
        const v = px[i];
        sum[phase] += v;
        if (v < lo[phase]) lo[phase] = v;
        if (v > hi[phase]) hi[phase] = v;
        if (++phase === 3) { phase = 0; n++; }
      }
    });
    ff.on('error', reject);
    ff.on('close', (code) => (code === 0 ? resolve({ mean: sum.map((s) => s / n / 255), min: lo.map((v) => v / 255),
      max: hi.map((v) => v / 255) }) : reject(new Error(`ffmpeg ${file}: exit ${code}`))));
  });
}

function recompute(rows) {  // rows: arrays of numbers
  const d = rows[0].length, n = rows.length;
  const min = Array(d).fill(Infinity), max = Array(d).fill(-Infinity), mean = Array(d).fill(0), std = Array(d).fill(0);
  for (const r of rows) r.forEach((v, i) => { min[i] = Math.min(min[i], v); max[i] = Math.max(max[i], v); mean[i] += v / n; });
  for (const r of rows) r.forEach((v, i) => { std[i] += (v - mean[i]) ** 2 / n; });
  return { min, max, mean, std: std.map(Math.sqrt), count: [n] };
}

function sameStats(got, want, what) {
  let ok = got !== undefined;
  for (const key of ['min', 'max', 'mean', 'std'])
    ok = ok && got[key].length === want[key].length && got[key].every((v, i) => near(Number(v), want[key][i], 1e-5));
  ok = ok && Number(got.count[0]) === want.count[0];
  check(ok, `${what}: min/max/mean/std/count match the values recomputed from the data read back`);
}

// The episode's own robot rows (joints.jsonl) and the exported dataset, one episode.
async function checkShipped(episode, out) {
  const r = run(auraEval, ['export', 'lerobot', episode, out]);
  check(r.status === 0, `export of ${episode} exits 0 (${r.stderr.trim().split('\n').pop()})`);
  if (r.status !== 0) return;
  const info = JSON.parse(readFileSync(join(out, 'meta/info.json'), 'utf8'));
  const stats = JSON.parse(readFileSync(join(out, 'meta/stats.json'), 'utf8'));
  const joints = readFileSync(join(episode, 'joints.jsonl'), 'utf8').trim().split('\n').map((l) => JSON.parse(l));
  const source = probeFrames(join(episode, 'workspace.mp4'));
  const rows = await readParquet(join(out, 'data/chunk-000/file-000.parquet'));
  const episodes = await readParquet(join(out, 'meta/episodes/chunk-000/file-000.parquet'));
  const tasks = await readParquet(join(out, 'meta/tasks.parquet'));
  const videoFile = join(out, info.video_path.replace('{video_key}', 'observation.images.workspace')
    .replace('{chunk_index:03d}', '000').replace('{file_index:03d}', '000'));
  const video = probeFrames(videoFile);

  check(info.codebase_version === 'v3.0', 'info.json codebase_version is v3.0');
  check(rows.length === joints.length && rows.length === source.frames,
    `data rows ${rows.length} = the episode's joints.jsonl rows ${joints.length} = its video frames ${source.frames}`);
  check(video.frames === rows.length, `the exported video (${videoFile}) has ${video.frames} frames, one a data row`);
  check(info.total_frames === rows.length && info.total_episodes === 1 && info.total_tasks === tasks.length &&
    tasks.length === 1 && info.splits.train === '0:1', 'info.json totals and splits match the tables read back');
  check(info.fps === 5, `info.json fps ${info.fps} is the video's 5`);
  const ws = info.features['observation.images.workspace'];
  check(ws && ws.dtype === 'video' && ws.shape[0] === video.height && ws.shape[1] === video.width,
    'the camera feature has the video\'s height and width');
  const columns = Object.keys(rows[0]).sort();
  const numeric = Object.keys(info.features).filter((k) => info.features[k].dtype !== 'video').sort();
  check(JSON.stringify(columns) === JSON.stringify(numeric), `data columns ${columns} = info.json's non-video features`);
  check(rows.every((row, k) => Number(row.frame_index) === k && Number(row.index) === k && Number(row.episode_index) === 0 &&
    Number(row.task_index) === 0), 'frame_index and index count 0..N-1; episode_index and task_index 0');
  check(rows.every((row) => near(row.timestamp, Number(row.frame_index) / info.fps, 1e-6)), 'timestamp = frame_index / fps on every row');
  check(rows.every((row, k) => row['observation.state'].length === 7 &&
    joints[k].q.every((q, j) => near(row['observation.state'][j], q, 1e-6)) &&
    near(row['observation.state'][6], joints[k].gripper, 1e-6)), 'observation.state is the episode\'s joints and gripper, frame by frame');
  check(rows.every((row, k) => row.action.every((a, j) => a === rows[Math.min(k + 1, rows.length - 1)]['observation.state'][j])),
    'action is the next frame\'s state');
  const ann = JSON.parse(readFileSync(join(episode, 'annotations.json'), 'utf8'));
  const inside = (t) => ann.interventions.some((iv) => t >= iv.start && t < iv.end);
  check(rows.every((row, k) => Number(row.intervention) === (inside(k / info.fps) ? 1 : 0)) &&
    rows.some((row) => Number(row.intervention) === 1), 'intervention labels match annotations.json\'s interventions');

  for (const feature of numeric) {
    const values = rows.map((row) => (Array.isArray(row[feature]) ? row[feature].map(Number) : [Number(row[feature])]));
    sameStats(stats[feature], recompute(values), `stats.json ${feature}`);
    const ep = episodes[0];
    sameStats({ min: ep[`stats/${feature}/min`], max: ep[`stats/${feature}/max`], mean: ep[`stats/${feature}/mean`],
      std: ep[`stats/${feature}/std`], count: ep[`stats/${feature}/count`] }, recompute(values), `episode stats ${feature}`);
  }
  const pixels = await videoChannelStats(videoFile);
  const img = stats['observation.images.workspace'];
  check(img.mean.every((m, c) => Math.abs(m[0][0] - pixels.mean[c]) < 0.01) &&
    img.min.every((m, c) => Math.abs(m[0][0] - pixels.min[c]) < 0.02) &&
    img.max.every((m, c) => Math.abs(m[0][0] - pixels.max[c]) < 0.02) && Number(img.count[0]) === video.frames,
    `image stats (3,1,1) match ffmpeg's decode: mean ${pixels.mean.map((v) => v.toFixed(3))}`);

  const e = episodes[0];
  check(episodes.length === 1 && Number(e.length) === rows.length && Number(e.dataset_from_index) === 0 &&
    Number(e.dataset_to_index) === rows.length && near(e['videos/observation.images.workspace/to_timestamp'], rows.length / info.fps, 1e-9) &&
    e.tasks[0] === 'hand_layup' && tasks[0].task === 'hand_layup' && Number(tasks[0].task_index) === 0,
    'the episode row: length, data range, video range, task "hand_layup" (tasks.parquet)');
  const taskBytes = readFileSync(join(out, 'meta/tasks.parquet'));
  const taskMeta = hyparquet.parquetMetadata(taskBytes.buffer.slice(taskBytes.byteOffset, taskBytes.byteOffset + taskBytes.length));
  const pandas = taskMeta.key_value_metadata?.find((kv) => kv.key === 'pandas');
  check(pandas !== undefined && JSON.stringify(JSON.parse(pandas.value).index_columns) === '["task"]',
    'tasks.parquet says pandas\' index is "task" (LeRobot looks tasks up by text)');
}

// A dataset of the h5dump'ed values of one signals.h5 dataset (hdf5-tools: an HDF5 reader
// apart from the library the exporter links).
function h5values(file, dataset) {
  const text = join(work, 'h5dump.txt');
  const r = run('h5dump', ['-d', dataset, '-y', '-w', '0', '-m', '%.17g', '-o', text, file]);
  if (r.status !== 0) throw new Error(`h5dump ${dataset} ${file} (Debian hdf5-tools): ${r.error ?? r.stderr}`);
  return readFileSync(text, 'utf8').split(/[\s,]+/).filter((v) => v !== '').map(Number);
}

// A recording of the twin (signals.h5, 10 fps) exported on its own: the robot sampled at
// each frame's recorded time, the latest sample at or before it (the first before any).
async function checkRecorded(rec, out) {
  const host = run(auraHost, ['--task', taskDir, '--speed', '0', '--intent', 'oracle', '--max-cycles', '150', '--set',
    'workflow_config.skill_executors.prog.config.evidence_rate_hz=50', '--record', rec, '--out', join(work, 'run')]);
  check(host.status === 0 && existsSync(join(rec, 'signals.h5')), `aura-host --record made an episode with signals.h5 (exit ${host.status})`);
  if (host.status !== 0) return console.log(host.stderr);
  const r = run(auraEval, ['export', 'lerobot', rec, out, '--task', 'lay up the laminate']);
  check(r.status === 0, `export of the recorded episode exits 0 (${r.stderr.trim().split('\n').pop()})`);
  if (r.status !== 0) return;
  const info = JSON.parse(readFileSync(join(out, 'meta/info.json'), 'utf8'));
  const rows = await readParquet(join(out, 'data/chunk-000/file-000.parquet'));
  const tasks = await readParquet(join(out, 'meta/tasks.parquet'));
  const h5 = join(rec, 'signals.h5');
  const frameT = h5values(h5, '/video/workspace/t'), robotT = h5values(h5, '/robot/t');
  const q = h5values(h5, '/robot/joint_positions'), gripper = h5values(h5, '/robot/gripper');
  const frames = probeFrames(join(rec, 'workspace.mp4')).frames;
  check(info.fps === 10 && rows.length === frames && frameT.length === frames && robotT.length > 0,
    `${rows.length} rows = the recording's ${frames} video frames = its ${frameT.length} frame times, at ${info.fps} fps`);
  check(rows.every((row, k) => near(row.timestamp, k / info.fps, 1e-6)), 'timestamp = frame_index / fps');
  const held = (t) => Math.max(0, robotT.findLastIndex((s) => s <= t));
  check(rows.every((row, k) => {
    const i = held(frameT[k]);
    return row['observation.state'].every((v, j) => near(v, j < 6 ? q[6 * i + j] : gripper[i], 1e-6));
  }), 'observation.state is signals.h5\'s joints and gripper at each frame\'s time (h5dump)');
  check(new Set(rows.map((row) => row['observation.state'][0])).size > 1, 'the recorded arm moves');
  const ann = JSON.parse(readFileSync(join(rec, 'annotations.json'), 'utf8'));
  const inside = (t) => ann.interventions.some((iv) => t >= iv.start && t < iv.end);
  check(ann.interventions.length > 0 && rows.every((row, k) => Number(row.intervention) === (inside(frameT[k]) ? 1 : 0)),
    `intervention labels match the recording's ${ann.interventions.length} interventions`);
  check(tasks.length === 1 && tasks[0].task === 'lay up the laminate', '--task names the task in tasks.parquet');
}

// The shipped episode twice: two episodes in one dataset, each with its own video file.
async function checkTwoEpisodes(shipped, out) {
  const r = run(auraEval, ['export', 'lerobot', shipped, shipped, out]);
  check(r.status === 0, 'export of two episodes exits 0');
  if (r.status !== 0) return;
  const info = JSON.parse(readFileSync(join(out, 'meta/info.json'), 'utf8'));
  const rows = await readParquet(join(out, 'data/chunk-000/file-000.parquet'));
  const episodes = await readParquet(join(out, 'meta/episodes/chunk-000/file-000.parquet'));
  const n = rows.length / 2;
  check(info.total_episodes === 2 && info.total_frames === rows.length && info.total_tasks === 1 && info.splits.train === '0:2' &&
    episodes.length === 2, `info.json: 2 episodes, ${rows.length} frames, 1 task`);
  check(Number(episodes[1].dataset_from_index) === n && Number(episodes[1].dataset_to_index) === 2 * n &&
    Number(episodes[1]['videos/observation.images.workspace/file_index']) === 1 &&
    probeFrames(join(out, 'videos/observation.images.workspace/chunk-000/file-001.mp4')).frames === n,
    'the second episode\'s data range and its own video file-001.mp4');
  check(rows.every((row, i) => Number(row.index) === i && Number(row.episode_index) === (i < n ? 0 : 1) &&
    Number(row.frame_index) === i % n), 'index runs over both episodes; frame_index restarts');
}

function expectError(args, pattern, what, env = {}) {
  const r = run(auraEval, args, env);
  check(r.status !== 0 && r.status !== null && pattern.test(r.stderr), `${what}: exit ${r.status}, "${r.stderr.trim()}"`);
}

rmSync(work, { recursive: true, force: true });
mkdirSync(work, { recursive: true });
const shipped = join(taskDir, 'episodes', 'twin_seed7');
await checkShipped(shipped, join(work, 'one'));
await checkTwoEpisodes(shipped, join(work, 'two'));
if (auraHost !== '-') {
  await checkRecorded(join(work, 'recorded'), join(work, 'rec_out'));
  expectError(['export', 'lerobot', shipped, join(work, 'recorded'), join(work, 'out_mixed')], /10 fps, but .* has 5/,
    'episodes at different frame rates');
}

for (const missing of ['workspace.mp4', 'annotations.json', 'joints.jsonl']) {
  const broken = join(work, `no_${missing}`, 'episodes', 'ep');
  cpSync(shipped, broken, { recursive: true });
  rmSync(join(broken, missing));
  const named = missing === 'joints.jsonl' ? /missing signals\.h5 or joints\.jsonl/ : new RegExp(`missing ${missing.replace('.', '\\.')}`);
  expectError(['export', 'lerobot', broken, join(work, `out_${missing}`)], named, `an episode without ${missing}`);
}
writeFileSync(join(work, 'full.txt'), 'x');
expectError(['export', 'lerobot', shipped, join(work, 'one')], /exists and is not an empty folder/, 'an OUT that holds a dataset');
expectError(['export', 'lerobot', join(work, 'nowhere'), join(work, 'out_nowhere')], /nowhere: not an episode folder/, 'a missing episode folder');
const bare = join(work, 'bare_writer');
mkdirSync(bare);
cpSync(join(taskDir, '..', '..', 'tools', 'lerobot-parquet', 'write_parquet.mjs'), join(bare, 'write_parquet.mjs'));
expectError(['export', 'lerobot', shipped, join(work, 'out_bare')], /npm package apache-arrow is not installed.*setup\.sh/s,
  'a writer without its npm packages', { AURA_PARQUET_WRITER: join(bare, 'write_parquet.mjs') });
expectError(['export', 'lerobot', shipped, join(work, 'out_nonode'), '--node', join(work, 'no-node')], /Node\.js.*not found/,
  'no node');

console.log(failures === 0 ? 'all checks passed' : `${failures} checks failed`);
process.exit(failures === 0 ? 0 : 1);
