// Joint positions of a BVH file as three.js sees them: BVHLoader, then an AnimationMixer
// sampled at each frame's time. Prints {"names": [...], "frames": [[[x, y, z], ...], ...]}.
import { readFileSync } from "node:fs";
import { AnimationMixer, Vector3 } from "three";
import { BVHLoader } from "three/examples/jsm/loaders/BVHLoader.js";

const text = readFileSync(process.argv[2], "utf8");
const { skeleton, clip } = new BVHLoader().parse(text);
const bones = skeleton.bones.filter((bone) => bone.name !== "ENDSITE");
const frameTime = Number(/Frame Time:\s*([0-9.eE+-]+)/.exec(text)[1]);
const count = Number(/Frames:\s*(\d+)/.exec(text)[1]);
const root = skeleton.bones[0];
const mixer = new AnimationMixer(root);
mixer.clipAction(clip).play();
const frames = [];
const at = new Vector3();
for (let i = 0; i < count; i++) {
  mixer.setTime(i * frameTime);
  root.updateMatrixWorld(true);
  frames.push(bones.map((bone) => bone.getWorldPosition(at).toArray()));
}
process.stdout.write(JSON.stringify({ names: bones.map((b) => b.name), frames }));
