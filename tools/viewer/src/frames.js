// frames.js: the one place where the simulator's frame meets three.js's.
//
// The simulator's inertial frame is x east, y north, z up (metres), yaw from +x towards
// +y, pitch nose-up (eq. 6). three.js defaults to y up; instead of swapping axes we tell
// three.js that up is +z (Object3D.DEFAULT_UP, set below before any object exists), so
// scene coordinates ARE the data's coordinates relative to origin_m, unchanged:
//   scene (x, y, z) = world (x, y, z) - origin_m          (origin_m: float64, from the packer)
// Positions stay small float32 numbers near the scene's middle (no jitter at 20 km), and
// toWorld() below is the only place the origin is added back.
import * as THREE from 'three';

export const UP = new THREE.Vector3(0, 0, 1);
THREE.Object3D.DEFAULT_UP.copy(UP);

// scene-relative float32 triple -> absolute world metres (float64)
export function toWorld(origin, x, y, z) {
  return [origin[0] + x, origin[1] + y, origin[2] + z];
}

// body -> world rotation for yaw psi, pitch theta (eq. 6): R = Rz(psi) * Ry(-theta).
// Columns: forward (cos th cos psi, cos th sin psi, sin th), left (-sin psi, cos psi, 0),
// up (-cos psi sin th, -sin psi sin th, cos th). The aircraft mesh has its nose on +x,
// left wing on +y and top on +z. Writes a scaled transform into a column-major 4x4 `m`
// at offset `o` (three.js's Matrix4.elements layout, also an InstancedMesh's instanceMatrix).
export function writeAttitudeMatrix(m, o, x, y, z, yaw, pitch, s) {
  const cy = Math.cos(yaw), sy = Math.sin(yaw);
  const cp = Math.cos(pitch), sp = Math.sin(pitch);
  m[o] = cy * cp * s;   m[o + 1] = sy * cp * s;  m[o + 2] = sp * s;  m[o + 3] = 0;
  m[o + 4] = -sy * s;   m[o + 5] = cy * s;       m[o + 6] = 0;       m[o + 7] = 0;
  m[o + 8] = -cy * sp * s; m[o + 9] = -sy * sp * s; m[o + 10] = cp * s; m[o + 11] = 0;
  m[o + 12] = x;        m[o + 13] = y;           m[o + 14] = z;      m[o + 15] = 1;
}
