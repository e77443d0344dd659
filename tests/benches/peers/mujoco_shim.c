/* The MuJoCo calls that the peers bench times, behind a small C API that hides MuJoCo's
 * struct layouts from Rust (tests/benches/peers/ffi.rs loads this object with dlopen).
 * Built by run.sh against the headers and library inside the `mujoco` wheel:
 *   cc -O3 -march=native -shared -fPIC mujoco_shim.c -I$MJ/include $MJ/libmujoco.so.* */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  mjModel* m;
  mjData* d;
} fxt_mj;

const char* fxt_mj_version(void) { return mj_versionString(); }

/* Loads an MJCF or URDF file. NULL with a message in err on failure, or if the model has
 * armature, damping or a dof count other than expected: the bench compares M and
 * C q̇ + g of the bare rigid-body model. */
void* fxt_mj_load(const char* path, int expected_nv, char* err, int err_len) {
  mjModel* m = mj_loadXML(path, NULL, err, err_len);
  if (!m) return NULL;
  if (m->nv != expected_nv) {
    snprintf(err, err_len, "model has nv = %d, expected %d", (int)m->nv, expected_nv);
    mj_deleteModel(m);
    return NULL;
  }
  for (int i = 0; i < m->nv; i++) {
    if (m->dof_armature[i] != 0 || m->dof_damping[i] != 0) {
      snprintf(err, err_len, "dof %d has armature %g, damping %g (must be 0)", i,
               m->dof_armature[i], m->dof_damping[i]);
      mj_deleteModel(m);
      return NULL;
    }
  }
  fxt_mj* h = malloc(sizeof *h);
  h->m = m;
  h->d = mj_makeData(m);
  return h;
}

void fxt_mj_free(void* p) {
  fxt_mj* h = p;
  mj_deleteData(h->d);
  mj_deleteModel(h->m);
  free(h);
}

/* Dense M(q), row-major nv x nv. */
void fxt_mj_mass(void* p, const double* q, double* out) {
  fxt_mj* h = p;
  memcpy(h->d->qpos, q, sizeof(double) * h->m->nq);
  mj_kinematics(h->m, h->d);
  mj_comPos(h->m, h->d);
  mj_crb(h->m, h->d);
  mj_fullM(h->m, h->d, out);
}

/* C(q, q̇) q̇ + g(q): mj_rne with flg_acc = 0. */
void fxt_mj_bias(void* p, const double* q, const double* qd, double* out) {
  fxt_mj* h = p;
  memcpy(h->d->qpos, q, sizeof(double) * h->m->nq);
  memcpy(h->d->qvel, qd, sizeof(double) * h->m->nv);
  mj_kinematics(h->m, h->d);
  mj_comPos(h->m, h->d);
  mj_comVel(h->m, h->d);
  mj_rne(h->m, h->d, 0, out);
}

/* Both, sharing the kinematics and com positions. */
void fxt_mj_mass_bias(void* p, const double* q, const double* qd, double* mass,
                      double* bias) {
  fxt_mj* h = p;
  memcpy(h->d->qpos, q, sizeof(double) * h->m->nq);
  memcpy(h->d->qvel, qd, sizeof(double) * h->m->nv);
  mj_kinematics(h->m, h->d);
  mj_comPos(h->m, h->d);
  mj_crb(h->m, h->d);
  mj_fullM(h->m, h->d, mass);
  mj_comVel(h->m, h->d);
  mj_rne(h->m, h->d, 0, bias);
}
