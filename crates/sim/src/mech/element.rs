//! Linear elastic constant-strain tetrahedra.
//!
//! Voigt order `[xx, yy, zz, yz, xz, xy]` with engineering shear strains
//! (`gamma = 2 eps`). Stresses tension-positive, Pa; strains dimensionless.

use blockfrac_mesh::quality::tet_volume;

/// Isotropic linear elasticity: Young's modulus (Pa) and Poisson's ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    /// Young's modulus E, Pa (> 0).
    pub youngs_modulus: f64,
    /// Poisson's ratio nu, 0 < nu < 0.5.
    pub poisson_ratio: f64,
}

impl Elastic {
    /// Lamé's first parameter lambda, Pa.
    pub fn lambda(&self) -> f64 {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }

    /// Shear modulus G, Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Bulk modulus K, Pa.
    pub fn bulk_modulus(&self) -> f64 {
        self.youngs_modulus / (3.0 * (1.0 - 2.0 * self.poisson_ratio))
    }

    /// Plane-strain modulus E' = E / (1 - nu^2), Pa.
    pub fn plane_strain_modulus(&self) -> f64 {
        self.youngs_modulus / (1.0 - self.poisson_ratio * self.poisson_ratio)
    }

    /// P-wave (constrained) modulus K + 4G/3, Pa.
    pub fn p_wave_modulus(&self) -> f64 {
        self.lambda() + 2.0 * self.shear_modulus()
    }

    /// Stress from strain (Voigt, engineering shear), Pa.
    #[inline(always)]
    pub fn stress(&self, eps: &[f64; 6]) -> [f64; 6] {
        let (l, g) = (self.lambda(), self.shear_modulus());
        let tr = eps[0] + eps[1] + eps[2];
        [
            l * tr + 2.0 * g * eps[0],
            l * tr + 2.0 * g * eps[1],
            l * tr + 2.0 * g * eps[2],
            g * eps[3],
            g * eps[4],
            g * eps[5],
        ]
    }
}

/// Gradients of the four linear shape functions of a tetrahedron (1/m) and its volume
/// (m3, signed).
pub fn shape_gradients(p: &[[f64; 3]; 4]) -> ([[f64; 3]; 4], f64) {
    let v = tet_volume(p);
    // grad N_i = (face opposite i area vector, pointing to i) / (3 V): use the inverse of
    // the Jacobian J = [p1-p0, p2-p0, p3-p0] (columns).
    let d = |i: usize| [p[i][0] - p[0][0], p[i][1] - p[0][1], p[i][2] - p[0][2]];
    let (a, b, c) = (d(1), d(2), d(3));
    let det = 6.0 * v;
    // Rows of J^{-1} are (b x c, c x a, a x b) / det.
    let cr = |u: [f64; 3], w: [f64; 3]| {
        [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ]
    };
    let g1 = cr(b, c).map(|x| x / det);
    let g2 = cr(c, a).map(|x| x / det);
    let g3 = cr(a, b).map(|x| x / det);
    let g0 = [0, 1, 2].map(|k| -(g1[k] + g2[k] + g3[k]));
    ([g0, g1, g2, g3], v)
}

/// Strain (Voigt, engineering shear) of a tetrahedron from its shape gradients and the
/// displacements (m) of its four nodes.
#[inline(always)]
pub fn strain(g: &[[f64; 3]; 4], u: &[f64]) -> [f64; 6] {
    let mut e = [0.0; 6];
    for i in 0..4 {
        let (ux, uy, uz) = (u[3 * i], u[3 * i + 1], u[3 * i + 2]);
        let [gx, gy, gz] = g[i];
        e[0] += gx * ux;
        e[1] += gy * uy;
        e[2] += gz * uz;
        e[3] += gz * uy + gy * uz;
        e[4] += gz * ux + gx * uz;
        e[5] += gy * ux + gx * uy;
    }
    e
}

/// Nodal forces `V B^T sigma` (N) of a tetrahedron carrying the uniform stress `s`
/// (Voigt, tension-positive, Pa): the internal force vector, 12 entries.
#[inline(always)]
pub fn internal_force(g: &[[f64; 3]; 4], volume: f64, s: &[f64; 6]) -> [f64; 12] {
    let mut f = [0.0; 12];
    for i in 0..4 {
        let [gx, gy, gz] = g[i];
        f[3 * i] = volume * (gx * s[0] + gy * s[5] + gz * s[4]);
        f[3 * i + 1] = volume * (gy * s[1] + gx * s[5] + gz * s[3]);
        f[3 * i + 2] = volume * (gz * s[2] + gy * s[3] + gx * s[4]);
    }
    f
}

/// The 12 x 12 stiffness `V B^T D B` of a tetrahedron (N/m), row-major, dof order
/// `[u0x, u0y, u0z, u1x, ...]`.
pub fn stiffness(p: &[[f64; 3]; 4], m: &Elastic) -> [f64; 144] {
    let (g, v) = shape_gradients(p);
    let mut k = [0.0; 144];
    // Column j of K is the internal force of the unit displacement of dof j.
    for j in 0..12 {
        let mut u = [0.0; 12];
        u[j] = 1.0;
        let f = internal_force(&g, v, &m.stress(&strain(&g, &u)));
        for i in 0..12 {
            k[12 * i + j] = f[i];
        }
    }
    k
}

/// Principal values of a symmetric tensor given in Voigt order
/// `[xx, yy, zz, yz, xz, xy]`, descending (closed form, Smith 1961).
pub fn principal_values(s: &[f64; 6]) -> [f64; 3] {
    let [xx, yy, zz, yz, xz, xy] = *s;
    let off = xy * xy + xz * xz + yz * yz;
    let q = (xx + yy + zz) / 3.0;
    if off == 0.0 {
        let mut d = [xx, yy, zz];
        d.sort_by(|a, b| b.total_cmp(a));
        return d;
    }
    let p2 = (xx - q).powi(2) + (yy - q).powi(2) + (zz - q).powi(2) + 2.0 * off;
    let p = (p2 / 6.0).sqrt();
    let b = [
        (xx - q) / p,
        (yy - q) / p,
        (zz - q) / p,
        yz / p,
        xz / p,
        xy / p,
    ];
    let det_b = b[0] * (b[1] * b[2] - b[3] * b[3]) - b[5] * (b[5] * b[2] - b[3] * b[4])
        + b[4] * (b[5] * b[3] - b[1] * b[4]);
    let phi = (det_b / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [e1, 3.0 * q - e1 - e3, e3]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tet() -> [[f64; 3]; 4] {
        [
            [0.1, 0.0, 0.05],
            [1.2, 0.1, 0.0],
            [0.2, 0.9, 0.1],
            [0.3, 0.2, 1.1],
        ]
    }

    const M: Elastic = Elastic {
        youngs_modulus: 20e9,
        poisson_ratio: 0.25,
    };

    #[test]
    fn linear_field_gives_its_gradient_as_strain() {
        let p = tet();
        let (g, v) = shape_gradients(&p);
        assert!(v > 0.0);
        // u = H x with a general H: strain = sym(H).
        let h = [[1e-3, 2e-4, -3e-4], [5e-4, -2e-3, 1e-4], [0.0, 7e-4, 4e-4]];
        let mut u = [0.0; 12];
        for i in 0..4 {
            for a in 0..3 {
                u[3 * i + a] = (0..3).map(|b| h[a][b] * p[i][b]).sum();
            }
        }
        let e = strain(&g, &u);
        let want = [
            h[0][0],
            h[1][1],
            h[2][2],
            h[1][2] + h[2][1],
            h[0][2] + h[2][0],
            h[0][1] + h[1][0],
        ];
        for k in 0..6 {
            assert!(
                (e[k] - want[k]).abs() < 1e-15,
                "{k}: {} vs {}",
                e[k],
                want[k]
            );
        }
    }

    #[test]
    fn stiffness_is_symmetric_with_six_rigid_modes() {
        let k = stiffness(&tet(), &M);
        let scale = k.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for i in 0..12 {
            for j in 0..12 {
                assert!((k[12 * i + j] - k[12 * j + i]).abs() < 1e-12 * scale);
            }
        }
        // Translations and an infinitesimal rotation produce no force.
        let p = tet();
        let modes: Vec<[f64; 12]> = vec![
            [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            std::array::from_fn(|d| if d % 3 == 2 { 1.0 } else { 0.0 }),
            std::array::from_fn(|d| {
                let (i, a) = (d / 3, d % 3);
                // rotation about z: (-y, x, 0)
                match a {
                    0 => -p[i][1],
                    1 => p[i][0],
                    _ => 0.0,
                }
            }),
        ];
        for u in modes {
            for i in 0..12 {
                let f: f64 = (0..12).map(|j| k[12 * i + j] * u[j]).sum();
                assert!(f.abs() < 1e-9 * scale, "{f}");
            }
        }
    }

    #[test]
    fn principal_values_of_a_rotated_tensor() {
        // diag(3, -1, 2) rotated by 30 deg about z: xx = 3 c^2 - s^2, yy = 3 s^2 - c^2,
        // xy = 4 c s.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let t = [
            3.0 * c * c - s * s,
            3.0 * s * s - c * c,
            2.0,
            0.0,
            0.0,
            4.0 * c * s,
        ];
        let e = principal_values(&t);
        for (a, b) in e.iter().zip([3.0, 2.0, -1.0]) {
            assert!((a - b).abs() < 1e-12, "{e:?}");
        }
        assert_eq!(
            principal_values(&[1.0, 5.0, -2.0, 0.0, 0.0, 0.0]),
            [5.0, 1.0, -2.0]
        );
    }

    #[test]
    fn uniform_stress_gives_face_tractions() {
        // V B^T s at each node equals sum over its faces of (A/3) s n.
        let p = tet();
        let (g, v) = shape_gradients(&p);
        let s = [3e6, -1e6, 2e6, 0.5e6, -0.7e6, 1.1e6];
        let f = internal_force(&g, v, &s);
        let sig = |n: [f64; 3]| {
            [
                s[0] * n[0] + s[5] * n[1] + s[4] * n[2],
                s[5] * n[0] + s[1] * n[1] + s[3] * n[2],
                s[4] * n[0] + s[3] * n[1] + s[2] * n[2],
            ]
        };
        use blockfrac_mesh::quality::{cross, sub};
        for i in 0..4 {
            let mut want = [0.0; 3];
            for (fi, lv) in blockfrac_mesh::TET_FACES.iter().enumerate() {
                if fi == i {
                    continue;
                }
                let q = lv.map(|j| p[j]);
                let an = cross(sub(q[1], q[0]), sub(q[2], q[0])).map(|x| 0.5 * x);
                let t = sig(an);
                for a in 0..3 {
                    want[a] += t[a] / 3.0;
                }
            }
            for a in 0..3 {
                assert!(
                    (f[3 * i + a] - want[a]).abs() < 1e-6,
                    "{} vs {}",
                    f[3 * i + a],
                    want[a]
                );
            }
        }
    }
}
