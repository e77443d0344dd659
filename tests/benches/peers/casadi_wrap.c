/* A plain C API over the functions that gen_casadi.py generates with CasADi's
 * CodeGenerator (iiwa_M, iiwa_bias, iiwa_M_bias), loaded by tests/benches/peers/ffi.rs
 * with dlopen. The generated file is included so the compiler sees one translation unit.
 * Built by run.sh: cc -O3 -march=native -shared -fPIC casadi_wrap.c -I$OUT */
#include "casadi_iiwa.c"

#define FXT_WORK 1000000
static casadi_int iw[FXT_WORK];
static casadi_real w[FXT_WORK];

/* 0 when every generated function's work arrays fit the static ones. */
int fxt_casadi_init(void) {
  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  if (iiwa_M_work(&sz_arg, &sz_res, &sz_iw, &sz_w) || sz_iw > FXT_WORK || sz_w > FXT_WORK)
    return 1;
  if (iiwa_bias_work(&sz_arg, &sz_res, &sz_iw, &sz_w) || sz_iw > FXT_WORK || sz_w > FXT_WORK)
    return 2;
  if (iiwa_M_bias_work(&sz_arg, &sz_res, &sz_iw, &sz_w) || sz_iw > FXT_WORK ||
      sz_w > FXT_WORK)
    return 3;
  return 0;
}

int fxt_casadi_dof(void) { return (int)iiwa_M_sparsity_in(0)[0]; }

/* Dense M(q), column-major (M is symmetric). */
int fxt_casadi_mass(const double* q, double* mass) {
  const casadi_real* arg[1] = {q};
  casadi_real* res[1] = {mass};
  return iiwa_M(arg, res, iw, w, 0);
}

/* C(q, q̇) q̇ + g(q). */
int fxt_casadi_bias(const double* q, const double* qd, double* bias) {
  const casadi_real* arg[2] = {q, qd};
  casadi_real* res[1] = {bias};
  return iiwa_bias(arg, res, iw, w, 0);
}

/* Both from one SX function, sharing subexpressions. */
int fxt_casadi_mass_bias(const double* q, const double* qd, double* mass, double* bias) {
  const casadi_real* arg[2] = {q, qd};
  casadi_real* res[2] = {mass, bias};
  return iiwa_M_bias(arg, res, iw, w, 0);
}
