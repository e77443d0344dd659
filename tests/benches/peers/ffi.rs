//! The peers of the `peers` bench, loaded at run time with `dlopen` from the shared objects
//! that `tests/benches/peers/run.sh` builds, so that the bench compiles and runs (FXT only)
//! on a machine without MuJoCo or CasADi.
//!
//! - `libfxt_mujoco.so`: `mujoco_shim.c` linked against the `mujoco` wheel's library;
//!   with `iiwa_peers.urdf`, the stripped copy that `peer_urdf.py` writes.
//! - `libfxt_casadi.so`: `casadi_wrap.c` around the C that `gen_casadi.py` generates.
//!
//! Both write into caller-owned arrays; MuJoCo's M is row-major, CasADi's column-major (M is
//! symmetric, so `[[f64; N]; N]` receives either).
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;

/// A shared object opened with `dlopen`; closed on drop.
struct Library(*mut c_void);

impl Library {
    fn open(path: &Path) -> Result<Self, String> {
        if !path.exists() {
            return Err(format!("{} not found", path.display()));
        }
        let c = CString::new(path.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: a valid C string; the libraries run no code at load time beyond their
        // own (MuJoCo's) initialisers.
        let handle = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if handle.is_null() {
            return Err(format!("dlopen {}: {}", path.display(), last_error()));
        }
        Ok(Self(handle))
    }

    /// The function `name`, as the function-pointer type `T`.
    ///
    /// # Safety
    /// `T` must be an `extern "C"` function pointer type matching the symbol's C signature.
    unsafe fn get<T: Copy>(&self, name: &str) -> Result<T, String> {
        assert_eq!(std::mem::size_of::<T>(), std::mem::size_of::<*mut c_void>());
        let c = CString::new(name).map_err(|e| e.to_string())?;
        let p = libc::dlsym(self.0, c.as_ptr());
        if p.is_null() {
            return Err(format!("dlsym {name}: {}", last_error()));
        }
        Ok(std::mem::transmute_copy(&p))
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: the handle came from dlopen and no symbol outlives `self` (the peers
        // below hold their library).
        unsafe { libc::dlclose(self.0) };
    }
}

fn last_error() -> String {
    // SAFETY: dlerror returns NULL or a C string valid until the next dl* call.
    let e = unsafe { libc::dlerror() };
    if e.is_null() {
        "unknown error".into()
    } else {
        unsafe { CStr::from_ptr(e) }.to_string_lossy().into_owned()
    }
}

type MjMass = unsafe extern "C" fn(*mut c_void, *const f64, *mut f64);
type MjBias = unsafe extern "C" fn(*mut c_void, *const f64, *const f64, *mut f64);
type MjBoth = unsafe extern "C" fn(*mut c_void, *const f64, *const f64, *mut f64, *mut f64);

/// MuJoCo's `mjModel` and `mjData` for one model, behind `mujoco_shim.c`.
pub struct MuJoCo {
    handle: *mut c_void,
    nv: usize,
    mass_fn: MjMass,
    bias_fn: MjBias,
    both_fn: MjBoth,
    free_fn: unsafe extern "C" fn(*mut c_void),
    /// `mj_versionString()`.
    pub version: String,
    _lib: Library,
}

impl MuJoCo {
    /// Loads `dir/libfxt_mujoco.so` and the model file `dir/model`, which must have `nv`
    /// degrees of freedom, no armature and no damping.
    pub fn load(dir: &Path, model: &str, nv: usize) -> Result<Self, String> {
        let lib = Library::open(&dir.join("libfxt_mujoco.so"))?;
        let path = dir.join(model);
        if !path.exists() {
            return Err(format!("{} not found", path.display()));
        }
        let c = CString::new(path.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: the types match mujoco_shim.c's definitions.
        unsafe {
            type Load =
                unsafe extern "C" fn(*const c_char, c_int, *mut c_char, c_int) -> *mut c_void;
            type Version = unsafe extern "C" fn() -> *const c_char;
            let load: Load = lib.get("fxt_mj_load")?;
            let version: Version = lib.get("fxt_mj_version")?;
            let mut err = [0 as c_char; 1000];
            let handle = load(
                c.as_ptr(),
                nv as c_int,
                err.as_mut_ptr(),
                err.len() as c_int,
            );
            if handle.is_null() {
                let msg = CStr::from_ptr(err.as_ptr()).to_string_lossy();
                return Err(format!("MuJoCo cannot load {}: {msg}", path.display()));
            }
            Ok(Self {
                handle,
                nv,
                mass_fn: lib.get("fxt_mj_mass")?,
                bias_fn: lib.get("fxt_mj_bias")?,
                both_fn: lib.get("fxt_mj_mass_bias")?,
                free_fn: lib.get("fxt_mj_free")?,
                version: CStr::from_ptr(version()).to_string_lossy().into_owned(),
                _lib: lib,
            })
        }
    }

    /// `mj_kinematics`, `mj_comPos`, `mj_crb`, `mj_fullM`: the dense M(q).
    pub fn mass<const N: usize>(&mut self, q: &[f64; N]) -> [[f64; N]; N] {
        assert_eq!(N, self.nv);
        let mut m = [[0.0; N]; N];
        // SAFETY: N = nv (asserted): arrays of nv and nv² doubles.
        unsafe { (self.mass_fn)(self.handle, q.as_ptr(), m.as_mut_ptr().cast()) };
        m
    }

    /// `mj_kinematics`, `mj_comPos`, `mj_comVel`, `mj_rne(flg_acc = 0)`: C q̇ + g.
    pub fn bias<const N: usize>(&mut self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        assert_eq!(N, self.nv);
        let mut b = [0.0; N];
        // SAFETY: as in `mass`.
        unsafe { (self.bias_fn)(self.handle, q.as_ptr(), qd.as_ptr(), b.as_mut_ptr()) };
        b
    }

    /// All six calls once, sharing the kinematics: (M, C q̇ + g).
    pub fn mass_bias<const N: usize>(
        &mut self,
        q: &[f64; N],
        qd: &[f64; N],
    ) -> ([[f64; N]; N], [f64; N]) {
        assert_eq!(N, self.nv);
        let (mut m, mut b) = ([[0.0; N]; N], [0.0; N]);
        // SAFETY: as in `mass`.
        unsafe {
            (self.both_fn)(
                self.handle,
                q.as_ptr(),
                qd.as_ptr(),
                m.as_mut_ptr().cast(),
                b.as_mut_ptr(),
            )
        };
        (m, b)
    }
}

impl Drop for MuJoCo {
    fn drop(&mut self) {
        // SAFETY: the handle came from fxt_mj_load and is freed once.
        unsafe { (self.free_fn)(self.handle) };
    }
}

type CsMass = unsafe extern "C" fn(*const f64, *mut f64) -> c_int;
type CsBias = unsafe extern "C" fn(*const f64, *const f64, *mut f64) -> c_int;
type CsBoth = unsafe extern "C" fn(*const f64, *const f64, *mut f64, *mut f64) -> c_int;

/// The CasADi-generated iiwa functions, behind `casadi_wrap.c` (static work arrays: one
/// instance per process).
pub struct CasADi {
    nv: usize,
    mass_fn: CsMass,
    bias_fn: CsBias,
    both_fn: CsBoth,
    _lib: Library,
}

impl CasADi {
    /// Loads `dir/libfxt_casadi.so`, whose functions must take `nv` coordinates.
    pub fn load(dir: &Path, nv: usize) -> Result<Self, String> {
        let lib = Library::open(&dir.join("libfxt_casadi.so"))?;
        // SAFETY: the types match casadi_wrap.c's definitions.
        unsafe {
            let init: unsafe extern "C" fn() -> c_int = lib.get("fxt_casadi_init")?;
            let dof: unsafe extern "C" fn() -> c_int = lib.get("fxt_casadi_dof")?;
            if init() != 0 {
                return Err("CasADi work arrays exceed casadi_wrap.c's".into());
            }
            if dof() as usize != nv {
                return Err(format!(
                    "CasADi functions take {} coordinates, not {nv}",
                    dof()
                ));
            }
            Ok(Self {
                nv,
                mass_fn: lib.get("fxt_casadi_mass")?,
                bias_fn: lib.get("fxt_casadi_bias")?,
                both_fn: lib.get("fxt_casadi_mass_bias")?,
                _lib: lib,
            })
        }
    }

    /// M(q) from adam's CRBA.
    pub fn mass<const N: usize>(&mut self, q: &[f64; N]) -> [[f64; N]; N] {
        assert_eq!(N, self.nv);
        let mut m = [[0.0; N]; N];
        // SAFETY: N = nv coordinates (asserted), N² outputs.
        unsafe { (self.mass_fn)(q.as_ptr(), m.as_mut_ptr().cast()) };
        m
    }

    /// C q̇ + g from adam's RNEA.
    pub fn bias<const N: usize>(&mut self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        assert_eq!(N, self.nv);
        let mut b = [0.0; N];
        // SAFETY: as in `mass`.
        unsafe { (self.bias_fn)(q.as_ptr(), qd.as_ptr(), b.as_mut_ptr()) };
        b
    }

    /// (M, C q̇ + g) from one generated function.
    pub fn mass_bias<const N: usize>(
        &mut self,
        q: &[f64; N],
        qd: &[f64; N],
    ) -> ([[f64; N]; N], [f64; N]) {
        assert_eq!(N, self.nv);
        let (mut m, mut b) = ([[0.0; N]; N], [0.0; N]);
        // SAFETY: as in `mass`.
        unsafe {
            (self.both_fn)(
                q.as_ptr(),
                qd.as_ptr(),
                m.as_mut_ptr().cast(),
                b.as_mut_ptr(),
            )
        };
        (m, b)
    }
}
