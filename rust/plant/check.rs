//! The checks a plant from outside the library passes before it runs (a plant
//! written in Python, a robot from a URDF): at its initial state and a few
//! states near it, `D` symmetric positive definite, the input matrix
//! invertible where the laws invert it, and `J W = 0`.

use super::actuation::solve_rolling_actuation_into;
use super::{ConstraintKind, Plant};
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Result};
use crate::linalg::{solve, sym_eigenvalues};
use nalgebra::{DMatrix, DVector, DefaultAllocator, OMatrix, OVector, U1};

/// Checks `plant` at `(pos0, nu0)` and three deterministic states near it;
/// errors name the field that failed (`plant.D`, `plant.B`, `plant.L` or
/// `plant.H`) and the state.
pub fn check_plant<Pl, S: Sizes>(
    plant: &Pl,
    pos0: &OVector<f64, S::P>,
    nu0: &OVector<f64, S::R>,
) -> Result<()>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    let dims = plant.dims();
    let holonomic = Pl::KIND == ConstraintKind::Holonomic;
    for k in 0..4 {
        let pos = OVector::<f64, S::P>::from_fn_generic(dims.p(), U1, |i, _| {
            pos0[i] + 0.01 * (k as f64) * ((i as f64 + 1.0) * 0.7).sin()
        });
        let nu = OVector::<f64, S::R>::from_fn_generic(dims.r(), U1, |i, _| {
            nu0[i] + 0.1 * (k as f64) * ((i as f64 + 2.0) * 1.3).cos()
        });
        let t = plant.evaluate(&pos, &nu)?;
        let at = || format!("at q = {:?}", t.q.as_slice());
        let asym = (&t.d - t.d.transpose()).amax();
        if !(asym <= 1e-9 * (1.0 + t.d.amax())) {
            return Err(Error::config(
                "plant.D",
                format!("not symmetric {} (|D - D^T| = {asym:e})", at()),
            ));
        }
        let lo = sym_eigenvalues(&t.d)[0];
        if !(lo > 0.0) {
            return Err(Error::config(
                "plant.D",
                format!("not positive definite {} (eigenvalue {lo:e})", at()),
            ));
        }
        // What the laws invert: B (holonomic, square), H^T B (nonholonomic)
        // or [B, J_n^T] (mixed).
        if let ConstraintKind::Mixed { rolling } = Pl::KIND {
            let f = OVector::<f64, S::N>::repeat_generic(dims.n(), U1, 1.0);
            let (mut a, mut rhs, mut x) =
                (DMatrix::zeros(0, 0), DVector::zeros(0), DVector::zeros(0));
            if !solve_rolling_actuation_into(&t, rolling, &f, &mut a, &mut rhs, &mut x) {
                return Err(Error::config(
                    "plant.B",
                    format!("[B, J_n^T] is singular {}", at()),
                ));
            }
        }
        let square = if holonomic || Pl::KIND != ConstraintKind::Nonholonomic {
            OMatrix::<f64, S::M, S::M>::from_fn_generic(dims.m(), dims.m(), |i, j| t.b[(i, j)])
        } else {
            let wtb = t.w.transpose() * &t.b;
            OMatrix::<f64, S::M, S::M>::from_fn_generic(dims.m(), dims.m(), |i, j| wtb[(i, j)])
        };
        let mixed = matches!(Pl::KIND, ConstraintKind::Mixed { .. });
        if !mixed && solve(&square, &OVector::repeat_generic(dims.m(), U1, 1.0)).is_none() {
            let name = if holonomic { "B" } else { "H^T B" };
            return Err(Error::config(
                "plant.B",
                format!("{name} is singular {}", at()),
            ));
        }
        let jw = (&t.j * &t.w).amax();
        if !(jw <= 1e-8 * (1.0 + t.j.amax() * t.w.amax())) {
            let (field, name) = if holonomic {
                ("plant.L", "L^T J^T")
            } else if mixed {
                ("plant.W", "J W")
            } else {
                ("plant.H", "J H")
            };
            return Err(Error::config(
                field,
                format!("{name} = {jw:e}, not 0, {}", at()),
            ));
        }
    }
    Ok(())
}
