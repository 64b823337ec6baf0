// The viscous algebra of rheology.hpp for a dimension dim = 2 or 3 (doc/design.md, "The
// dimension as a parameter"; doc/theory.md §7, the 3-D layered law). Voigt components: normals
// first, then shears; 2-D (11, 22, 12), 3-D (11, 22, 33, 23, 13, 12). Strain rates carry
// engineering shears (2 D_ij), stresses plain ones (s_ij). The 2-D instantiation is the 2-D
// code's: rheology.hpp's functions are its 2-D forms, bit for bit (tests/unit/test_voigt.cpp).
#pragma once

namespace lamina {
namespace rheology {

template <int dim> struct Voigt {
  static_assert(dim == 2 || dim == 3, "2-D or 3-D");
  static constexpr int size = dim * (dim + 1) / 2;
  using Matrix = double[size][size];
  // The tensor indices (i, j), i <= j, of Voigt component I.
  static constexpr void index(int I, int *i, int *j) {
    constexpr int pairs2[3][2] = {{0, 0}, {1, 1}, {0, 1}};
    constexpr int pairs3[6][2] = {{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
    *i = dim == 2 ? pairs2[I][0] : pairs3[I][0];
    *j = dim == 2 ? pairs2[I][1] : pairs3[I][1];
  }
  static constexpr bool isShear(int I) { return I >= dim; }

  // C_iso = 2 eta diag(1, .., 1, 1/2, .., 1/2): s = 2 eta D.
  static void isotropicViscous(double eta, Matrix C);
  // The layer-parallel shear projector of paper eq. (4) for a unit normal n in any dimension:
  // Lambda_ijkl = (n_i n_k d_jl + n_j n_k d_il + n_i n_l d_jk + n_j n_l d_ik) / 2 - 2 n_i n_j n_k n_l,
  // so that Lambda : D = n (x) Dn + Dn (x) n - 2 (n . Dn) n (x) n (the shear of the planes normal to n).
  static void layerProjector(const double n[dim], Matrix L);
  // Paper eq. (8): C = C_iso - 2 (eta - eta_s) Lambda(n); eta_s = eta gives C_iso.
  static void layeredViscous(double eta, double etaS, const double n[dim], Matrix C);
  // e_II = sqrt(d : d / 2), d the deviator of D (trace / dim removed).
  static double strainRateInvariant(const double D[size]);
  // The deviator of a stress (trace / dim removed from the normals).
  static void deviator(const double s[size], double out[size]);
  // The rate of the normal m of a material surface, m_dot = -L^T m (L_ij = dv_i / dx_j).
  static void materialNormalRate(const double L[dim][dim], const double m[dim], double mdot[dim]);
  // The spins of the corotational rates (paper eq. 1, 2): the continuum spin W = (L - L^T) / 2
  // and the director's W^n = W - (D lambda - lambda D), lambda = n (x) n, whose W^n n is the
  // director rate of eq. (1). In 2-D both are W_12 of rheology.hpp's continuumSpin, directorSpin.
  static void continuumSpin(const double L[dim][dim], double W[dim][dim]);
  static void directorSpin(const double L[dim][dim], const double n[dim], double W[dim][dim]);
  // The old stress carried over dt by the spin W, exactly: R s R^T with R = exp(W dt) (in 3-D by
  // Rodrigues' formula about the axial vector of W). 2-D: rheology::rotateStress(s, W_12 dt).
  static void rotateStress(const double s[size], const double W[dim][dim], double dt, double out[size]);
  // The history split chi_n (I - Pi) s_hat + chi_s Pi s_hat, with Pi s = n (x) sn + sn (x) n
  // - 2 (n . sn) n (x) n the layer-parallel shear part of a stress (Lambda of eq. 4 acting on
  // stresses). 2-D: rheology::historyStress.
  static void historyStress(const double sHat[size], const double n[dim], double chiN, double chiS, double out[size]);
  // Voigt vector <-> symmetric tensor; engineering: the shears of v are 2 T_ij.
  static void toTensor(const double v[size], bool engineering, double T[dim][dim]);
  static void fromTensor(const double T[dim][dim], bool engineering, double v[size]);
};

// The 2-D closed forms (the same tensors, written out as the 2-D code always had them).
template <> void Voigt<2>::layerProjector(const double n[2], Matrix L);
template <> double Voigt<2>::strainRateInvariant(const double D[3]);
template <> void Voigt<2>::deviator(const double s[3], double out[3]);

extern template struct Voigt<2>;
extern template struct Voigt<3>;

} // namespace rheology
} // namespace lamina
