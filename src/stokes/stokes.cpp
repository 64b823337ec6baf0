#include "lamina/stokes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "lamina/archive.hpp"
#include "lamina/kernels.hpp"
#include "lamina/log.hpp"
#include "lamina/options.hpp"
#include "lamina/rheology.hpp"

namespace lamina {

const char *wallTypeName(WallType t) {
  switch (t) {
  case WallType::FreeSlip: return "free_slip";
  case WallType::NoSlip: return "no_slip";
  case WallType::Velocity: return "velocity";
  case WallType::Open: return "open";
  }
  return "?";
}

StokesSystem::~StokesSystem() {
  KSPDestroy(&ksp_);
  MatNullSpaceDestroy(&nullspace_);
  MatDestroy(&A_);
  MatDestroy(&Sp_);
  VecDestroy(&x_);
  VecDestroy(&bfbtMass_);
  VecDestroy(&guess_);
  VecDestroy(&b_);
  VecDestroy(&r_);
  ISDestroy(&isVelocity_);
  ISDestroy(&isSchur_);
}

PetscErrorCode StokesSystem::markDirichlet() {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const PetscInt dofs = m.nodalDofs();
  const int dim = m.dim(), walls = 2 * dim;
  fixed_.assign(m.ghostedNodes() * dofs, 0);
  fixedValue_.assign(m.ghostedNodes() * dofs, 0.0);
  for (PetscInt n = 0; n < m.ghostedNodes(); ++n) {
    PetscInt g[3];
    m.nodeGridIndex(n, g);
    // Wall 2 a + s is side s of axis a; a periodic x has no side walls.
    bool on[kMaxWalls];
    for (int w = 0; w < walls; ++w) on[w] = !(w < 2 && m.periodicX()) && g[w / 2] == (w % 2 ? m.nodes(w / 2) - 1 : 0);
    double value[3] = {0, 0, 0};
    if (bc_.velocity) bc_.velocity(m.nodeCoordinates(n), value);
    bool noSlip = false;
    for (int w = 0; w < walls; ++w) {
      if (!on[w]) continue;
      switch (bc_.wall[w]) {
      case WallType::FreeSlip: fixed_[dofs * n + w / 2] = 1; break;
      case WallType::NoSlip: noSlip = true; /* fall through */
      case WallType::Velocity:
        for (int c = 0; c < dim; ++c) fixed_[dofs * n + c] = 1;
        break;
      case WallType::Open: break;
      }
    }
    for (int c = 0; c < dim; ++c)
      if (fixed_[dofs * n + c]) fixedValue_[dofs * n + c] = noSlip ? 0.0 : value[c];
    if (m.layout().rotation)
      for (int w = 0; w < 4; ++w)
        if (on[w] && bc_.rotationFixed[w]) fixed_[dofs * n + m.layout().rotationComponent()] = 1;  // phi3 = 0
  }
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::setup(const Mesh &mesh, const BoundaryConditions &bc, bool compressible) {
  PetscFunctionBeginUser;
  mesh_ = &mesh;
  bc_ = bc;
  const char *blocks[] = {"schur", "velocity"};
  PetscInt block = (PetscInt)rotationBlock_;
  const char *pres[] = {"mass", "lsc", "wbfbt"};
  PetscInt pre = (PetscInt)schurPre_;
  PetscBool multigrid = PETSC_FALSE, contrastSet = PETSC_FALSE;
  PetscOptionsBegin(mesh.comm(), "stokes_", "Lamina Stokes solver layout", NULL);
  PetscCall(LaminaOptionsEList("-rotation_block", "Cosserat rotation in the outer fieldsplit: with the pressure and multiplier (schur) or with the velocity", NULL,
                              blocks, 2, blocks[block], &block, NULL));
  PetscCall(LaminaOptionsEList("-schur_pre",
                              "Schur preconditioner of the p split: viscosity-scaled mass matrix, LSC (diag(A) weights; default with -quadrature particles) or "
                              "w-BFBt (sqrt(eta)-weighted lumped mass)",
                              NULL, pres, 3, pres[pre], &pre, &schurPreSet_));
  PetscCall(LaminaOptionsBool("-velocity_strips",
                              "Velocity split: BoomerAMG then an exact solve on the stiff elements' strips (multiplicative PCCOMPOSITE with PCASM)", NULL,
                              velocityStrips_, &velocityStrips_, NULL));
  PetscCall(LaminaOptionsBool("-velocity_mg",
                              "Velocity split: geometric multigrid (PCMG, Galerkin) on the DMDA hierarchy, coarsened to 4 elements in the shortest direction (Q1 only)",
                              NULL, multigrid, &multigrid, NULL));
  PetscCall(LaminaOptionsInt("-velocity_mg_levels", "Velocity split: geometric multigrid on this many DMDA levels (0: BoomerAMG, or -stokes_velocity_mg's)", NULL,
                             velocityMGLevels_, &velocityMGLevels_, NULL));
  PetscCall(LaminaOptionsReal("-strip_contrast", "With -stokes_velocity_strips: elements with this times the smallest viscosity are stiff", NULL,
                              stripContrast_, &stripContrast_, &contrastSet));
  PetscOptionsEnd();
  PetscCheck(!contrastSet || velocityStrips_, mesh.comm(), kInputError, "option -stokes_strip_contrast: it sets the strips of -stokes_velocity_strips, which is off");
  PetscCheck(stripContrast_ > 1, mesh.comm(), kInputError, "option -stokes_strip_contrast: %g must be above 1", (double)stripContrast_);
  PetscCheck(velocityMGLevels_ >= 0, mesh.comm(), kInputError, "option -stokes_velocity_mg_levels: %" PetscInt_FMT " must be 0 (off) or more", velocityMGLevels_);
  // Whether `levels` levels (levels - 1 halvings) divide every direction and leave `left` or
  // more elements on the coarsest.
  const auto coarsens = [&mesh](PetscInt levels, PetscInt left) {
    const PetscInt f = (PetscInt)1 << (levels - 1);
    for (int a = 0; a < mesh.dim(); ++a)
      if (mesh.elements(a) % f != 0 || mesh.elements(a) / f < left) return false;
    return true;
  };
  if (multigrid && velocityMGLevels_ == 0) {  // halve while every direction keeps 4 or more elements
    while (coarsens(velocityMGLevels_ + 1, 4)) ++velocityMGLevels_;
    PetscCheck(velocityMGLevels_ > 1, mesh.comm(), kInputError,
               "option -stokes_velocity_mg: the mesh cannot be halved to a coarser grid with 4 or more elements in each direction");
  }
  if (velocityMGLevels_ > 0) {
    // The DMDA hierarchy's interpolation is of a closed box: across a periodic seam it does not
    // contract (500 iterations to DIVERGED_ITS where BoomerAMG takes 57).
    PetscCheck(!mesh.periodicX(), mesh.comm(), kInputError, "option -stokes_velocity_mg: the velocity multigrid does not take -periodic_x (BoomerAMG, the default, does)");
    PetscCheck(mesh.order() == 1, mesh.comm(), kInputError, "option -stokes_velocity_mg_levels: the velocity multigrid's interpolation is Q1's (-element q1p0)");
    PetscCheck(!velocityStrips_, mesh.comm(), kInputError, "option -stokes_velocity_mg_levels: use it or -stokes_velocity_strips, not both");
    PetscCheck(coarsens(velocityMGLevels_, 2), mesh.comm(), kInputError,
               "option -stokes_velocity_mg_levels: %" PetscInt_FMT " levels need the elements in each direction divisible by %" PetscInt_FMT " with 2 or more left",
               velocityMGLevels_, (PetscInt)1 << (velocityMGLevels_ - 1));
  }
  rotationBlock_ = (RotationBlock)block;
  schurPre_ = (SchurPre)pre;
  PetscCheck(!(schurPreSet_ && schurPre_ == SchurPre::Lsc && mesh.layout().rotation), mesh.comm(), kInputError,
             "option -stokes_schur_pre lsc: couple stresses precondition their Schur split with the rotation Schur design (LSC is not applied there); use mass");
  if (weightedBFBt()) {
    PetscCheck(!mesh.layout().rotation, mesh.comm(), kInputError,
               "option -stokes_schur_pre wbfbt: couple stresses put the rotation into the velocity or the Schur split; w-BFBt approximates the plain Stokes Schur complement only");
    PetscCheck(!compressible, mesh.comm(), kInputError,
               "option -stokes_schur_pre wbfbt: a material has a finite bulk viscosity, and w-BFBt leaves out the pressure block it adds (use mass or lsc)");
  }
  PetscCall(markDirichlet());
  PetscCall(DMCreateGlobalVector(mesh.pack(), &x_));
  PetscCall(VecDuplicate(x_, &b_));
  PetscInt nLocal;
  PetscCall(VecGetLocalSize(x_, &nLocal));

  // Preallocated exactly from the grid connectivity; a missed entry is an error, not a malloc.
  PetscCall(PetscLogEventBegin(logEvents().preallocate, 0, 0, 0, 0));
  std::vector<PetscInt> dnz, onz;
  mesh.preallocation(&dnz, &onz);
  PetscCheck((PetscInt)dnz.size() == nLocal, mesh.comm(), PETSC_ERR_PLIB, "preallocation row count mismatch");
  PetscCall(MatCreate(mesh.comm(), &A_));
  PetscCall(MatSetSizes(A_, nLocal, nLocal, PETSC_DETERMINE, PETSC_DETERMINE));
  PetscCall(MatSetOptionsPrefix(A_, "stokes_"));
  PetscCall(MatSetType(A_, MATAIJ));
  PetscCall(MatSeqAIJSetPreallocation(A_, 0, dnz.data()));
  PetscCall(MatMPIAIJSetPreallocation(A_, 0, dnz.data(), 0, onz.data()));
  PetscCall(PetscLogEventEnd(logEvents().preallocate, 0, 0, 0, 0));
  PetscCall(MatSetOption(A_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));

  // Schur-complement preconditioner: minus the viscosity-scaled pressure mass matrix.
  PetscInt npLocal;
  PetscCall(ISGetLocalSize(mesh.pressureIS(), &npLocal));
  const PetscInt np = mesh.cellDofs();
  PetscCall(MatCreateAIJ(mesh.comm(), npLocal, npLocal, PETSC_DETERMINE, PETSC_DETERMINE, np, NULL,
                         0, NULL, &Sp_));
  PetscCall(MatSetOption(Sp_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));

  // Closed box: every wall that exists (a periodic x has none at the sides) fixes the normal
  // velocity, so the pressure floats.
  closed_ = !compressible;
  for (int w = mesh.periodicX() ? 2 : 0; w < 2 * mesh.dim(); ++w) closed_ = closed_ && bc_.wall[w] != WallType::Open;
  if (closed_) PetscCall(createPressureNullSpace());
  // Now rather than at the first solve: a preset that does not fit the fields stops the run
  // before any output exists.
  PetscCall(configureSolver());
  PetscFunctionReturn(0);
}

// Pressure modes the discrete system cannot see. A closed box leaves the constant. Q1-P0 with
// both velocity components prescribed on every wall also leaves the checkerboard
// p_e = (-1)^(i+j) / area_e (exact on any tensor-product mesh: the four element contributions
// to every interior node cancel), whose amount a Krylov solve would otherwise leave to chance.
// In 3-D, hexahedral Q1-P0 enclosed by prescribed velocities has a whole family of such modes
// ((-1)^(i+j) f(k) for any f, and its permutations): only the constant is removed there, and
// the 3-D scenes keep a free-slip wall (doc/design.md, "The dimension as a parameter").
PetscErrorCode StokesSystem::createPressureNullSpace() {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  auto both = [](WallType t) { return t == WallType::Velocity || t == WallType::NoSlip; };
  // Periodic x: the checkerboard wraps consistently only for an even number of columns.
  bool enclosed = m.dim() == 2 && both(bc_.wall[kBottom]) && both(bc_.wall[kTop]) &&
                  (m.periodicX() ? m.mx() % 2 == 0 : both(bc_.wall[kLeft]) && both(bc_.wall[kRight]));
  const bool checkerboard = enclosed && m.element().pressureDofsPerElement() == 1;
  Vec modes[2];
  const PetscInt nmodes = checkerboard ? 2 : 1;
  for (PetscInt k = 0; k < nmodes; ++k) {
    PetscCall(VecDuplicate(x_, &modes[k]));
    PetscCall(VecZeroEntries(modes[k]));
  }
  for (PetscInt ek = m.ez0(); ek < m.ez1(); ++ek)
    for (PetscInt ej = m.ey0(); ej < m.ey1(); ++ej)
      for (PetscInt ei = m.ex0(); ei < m.ex1(); ++ei) {
        const PetscInt e[3] = {ei, ej, ek};
        const PetscInt row = m.pressureGlobalIndex(e, 0);
        PetscCall(VecSetValue(modes[0], row, 1.0, INSERT_VALUES));
        if (!checkerboard) continue;
        const double area = m.elementVolume(e);
        PetscCall(VecSetValue(modes[1], row, ((ei + ej) % 2 ? -1.0 : 1.0) / area, INSERT_VALUES));
      }
  for (PetscInt k = 0; k < nmodes; ++k) {
    PetscCall(VecAssemblyBegin(modes[k]));
    PetscCall(VecAssemblyEnd(modes[k]));
  }
  // Orthonormal basis (Gram-Schmidt), as MatNullSpaceCreate requires.
  PetscCall(VecNormalize(modes[0], NULL));
  if (nmodes == 2) {
    PetscScalar dot;
    PetscCall(VecDot(modes[1], modes[0], &dot));
    PetscCall(VecAXPY(modes[1], -dot, modes[0]));
    PetscCall(VecNormalize(modes[1], NULL));
  }
  PetscCall(MatNullSpaceCreate(m.comm(), PETSC_FALSE, nmodes, modes, &nullspace_));
  for (PetscInt k = 0; k < nmodes; ++k) PetscCall(VecDestroy(&modes[k]));
  PetscCall(MatSetNullSpace(A_, nullspace_));
  PetscFunctionReturn(0);
}

// The one assembly loop: element kernels (src/stokes/kernels.cpp) at the quadrature points,
// boundary conditions by elimination, scattered into A, b and the Schur preconditioner Sp.
template <int dim> PetscErrorCode StokesSystem::assemblyLoop(Mat A, Vec b, Mat Sp, const QuadratureSourceT<dim> &quadrature) {
  PetscFunctionBeginUser;
  using namespace kernels;
  const Mesh &m = *mesh_;
  const ElementTypeT<dim> &el = m.elementType<dim>();
  const int nen = el.nodesPerElement(), np = el.pressureDofsPerElement();
  const PetscInt dofs = m.nodalDofs();
  const int nc = (int)m.cellDofs();  // pressure dofs, then the penalty multiplier if any
  const bool cosserat = m.layout().rotation, mixed = m.layout().multiplier;  // mixed: one-point penalty with a multiplier per element
  ElementSystemT<dim> es(nen, (int)dofs, np, nc);
  const int nu = es.nu(), n = es.n();
  PetscInt spStart = 0;
  if (Sp) PetscCall(MatGetOwnershipRange(Sp, &spStart, NULL));
  const bool operatorOnly = !b;  // Newton's Jacobian: the spin multipliers stay assemble()'s
  constexpr int kDofs = kMaxElementDofs<dim>;
  PetscInt nodes[kMaxNodes<dim>], idx[kDofs];
  double X[kMaxNodes<dim>][dim], Np[kMaxPressure<dim>];
  std::vector<QuadraturePointT<dim>> qps;
  // Monolithic corotation: the last iterate (the solution vector) at the element's nodes.
  const PetscScalar *iterate = nullptr;
  Vec iterateNodal = nullptr;
  if (linearisedCorotation_) {
    Vec u, p;
    PetscCall(DMGetLocalVector(m.nodal(), &iterateNodal));
    PetscCall(DMCompositeGetAccess(m.pack(), x_, &u, &p));
    PetscCall(DMGlobalToLocal(m.nodal(), u, INSERT_VALUES, iterateNodal));
    PetscCall(DMCompositeRestoreAccess(m.pack(), x_, &u, &p));
    PetscCall(VecGetArrayRead(iterateNodal, &iterate));
  }
  double uk[kDofs];
  auto unit = [](const double v[2], double out[2]) {  // averaged directors are renormalised here
    const double len = std::hypot(v[0], v[1]);
    out[0] = len > 0 ? v[0] / len : 0, out[1] = len > 0 ? v[1] / len : 1;
  };

  if (!operatorOnly) spinPenalty_.assign(mixed ? m.ownedElements() : 0, 0.0), spinHistory_.assign(mixed ? m.ownedElements() : 0, 0.0);
  const bool viscosities = velocityStrips_ && !operatorOnly;  // the strips' element viscosities
  if (viscosities) elementViscosity_.assign(m.ownedElements(), 0.0);
  const bool bfbtWeights = weightedBFBt() && !operatorOnly;  // w-BFBt's C = M~_u(sqrt(eta))
  double lumped[kMaxNodes<dim>];
  PetscErrorCode ierr = 0;
  m.forOwnedElements([&](const PetscInt e[3]) {
    if (ierr) return;
    const PetscInt ei = e[0], ej = e[1];
      m.template elementGeometry<dim>(e, nodes, X);
      for (int a = 0; a < nen; ++a)
        for (int c = 0; c < dofs; ++c) idx[es.vel(a, c)] = m.nodalGlobalIndex(nodes[a], c);
      for (int k = 0; k < nc; ++k) idx[nu + k] = m.pressureGlobalIndex(e, k);
      es.clear();
      if (iterate)
        for (int a = 0; a < nen; ++a)
          for (int c = 0; c < dofs; ++c) uk[es.vel(a, c)] = PetscRealPart(iterate[dofs * nodes[a] + c]);
      quadrature.points(e, qps);
      if (viscosities) {
        double sum = 0, weights = 0;
        for (const QuadraturePointT<dim> &q : qps) sum += q.weight * q.c.eta, weights += q.weight;
        elementViscosity_[m.cellLocalIndex(e[0], e[1], e[2])] = sum / weights;
      }
      if (bfbtWeights) std::fill(lumped, lumped + nen, 0.0);
      for (const QuadraturePointT<dim> &q : qps) {
        PointGeometryT<dim> g;
        kernels::mapPoint(el, X, q.xi, g);
        el.pressureBasis(q.xi, Np);
        const double w = q.weight * g.detJ;
        if (bfbtWeights) {
          const double ws = w * std::sqrt(q.c.eta);
          for (int a = 0; a < nen; ++a) lumped[a] += ws * g.N[a];
        }
        addViscousPressure(g, q.c, Np, w, es);
        addForces(g, q.c, w, es);
        if constexpr (dim == 2) {
          if (iterate && (q.c.corotation[0] != 0 || q.c.corotation[1] != 0 || q.c.corotation[2] != 0)) {
            double nd[2], r[kDofs];
            unit(q.c.n, nd);
            spinRow(g, nd, q.c.continuumSpin, es, r);
            addCorotation(g, q.c.corotation, r, uk, w, es);
          }
        }
        addPressureBlock(q.c, Np, w, es);
      }
      if constexpr (dim == 2) if (cosserat) {
        // Penalty on the relative spin (doc/theory.md §9), at each point (full) or with the
        // element-average coefficients on the multiplier's space (one point, paper Fig. 7: once
        // at the centre for Q1-P0's constant; the element's Gauss rule for Q2-P1's P1 modes); the
        // bending law always with the full rule (at one point it leaves phi3 checkerboards free).
        double etaShear = 0, wsum = 0;
        for (const QuadraturePoint &q : qps) {
          double nd[2];
          unit(q.c.n, nd);
          etaShear += q.weight * rheology::layerShearViscosity(q.c.C, nd), wsum += q.weight;
        }
        etaShear /= wsum;
        auto penaltyPoint = [&](const double xi[2], double w, const SpinPenalty &penalty, const double nd[2]) {
          PointGeometry g;
          kernels::mapPoint(el, X, xi, g);
          double r[kMaxDofs], Nl[kMaxPressureDofs];
          relativeSpinRow(g, nd, es, r);
          el.pressureBasis(xi, Nl);
          addPenalty(r, penalty, w * g.detJ, mixed, etaShear, Nl, es);
        };
        SpinPenalty average{0, 0, false};
        double nsum[2] = {0, 0}, total = 0;
        for (const QuadraturePoint &q : qps) {
          double nd[2];
          unit(q.c.n, nd);
          PointGeometry g;
          kernels::mapPoint(el, X, q.xi, g);
          addBending(g, q.c.bending, q.c.coupleHistory, nd, q.weight * g.detJ, es);
          if (penaltyQuadrature_ == PenaltyQuadrature::Full) penaltyPoint(q.xi, q.weight, {q.c.penalty, q.c.penaltyHistory, q.c.exactConstraint}, nd);
          average.P += q.weight * q.c.penalty, average.history += q.weight * q.c.penaltyHistory, total += q.weight;
          average.exact = average.exact || q.c.exactConstraint;
          nsum[0] += q.weight * q.c.n[0], nsum[1] += q.weight * q.c.n[1];
        }
        if (penaltyQuadrature_ == PenaltyQuadrature::OnePoint) {
          double nd[2];
          unit(nsum, nd);
          average.P /= total, average.history /= total;
          if (el.order() == 1) {
            const double centre[2] = {0, 0};
            penaltyPoint(centre, total, average, nd);
          } else {
            const auto &rule = el.assemblyRule();
            double ruleSum = 0;
            for (const auto &p : rule) ruleSum += p.weight;
            for (const auto &p : rule) penaltyPoint(p.xi, p.weight * total / ruleSum, average, nd);
          }
          if (mixed && !operatorOnly) {
            const PetscInt cell = m.cellLocalIndex(ei, ej);
            spinPenalty_[cell] = average.exact ? 0.0 : average.P, spinHistory_[cell] = average.history;
          }
        }
      }
      // Traction on a wall's free components (natural condition): 2-point Gauss along each
      // tangential axis of the face (a flat face: its measure over the reference face's).
      const double gp = 1.0 / std::sqrt(3.0);
      for (int wl = 0; wl < 2 * dim; ++wl) {
        const int axis = wl / 2;
        const bool onWall = !(axis == 0 && m.periodicX()) && e[axis] == (wl % 2 ? m.elements(axis) - 1 : 0);
        if (!onWall || !bc_.traction[wl]) continue;
        const double side = wl % 2 ? 1.0 : -1.0;
        const double ds = m.faceMeasure(e, axis, wl % 2) / (1 << (dim - 1));
        for (int t = 0; t < (dim == 2 ? 2 : 4); ++t) {
          double xi[dim];
          for (int a = 0, k = 0; a < dim; ++a) xi[a] = a == axis ? side : ((t >> k++) & 1 ? gp : -gp);
          PointGeometryT<dim> g;
          kernels::mapPoint(el, X, xi, g);
          double tr[dim];
          bc_.traction[wl](g.x, tr);
          addTraction(g, tr, ds, es);  // weight 1
        }
      }
      bool fixed[kDofs];
      double values[kDofs];
      for (int a = 0; a < nen; ++a)
        for (int c = 0; c < dofs; ++c) {
          const PetscInt ld = dofs * nodes[a] + c;
          fixed[es.vel(a, c)] = fixed_[ld], values[es.vel(a, c)] = fixedValue_[ld];
        }
      eliminateDirichlet(fixed, values, es);
      ierr = MatSetValues(A, n, idx, n, idx, es.E, ADD_VALUES);
      if (ierr || operatorOnly) return;
      ierr = VecSetValues(b, n, idx, es.F, ADD_VALUES);
      if (ierr) return;
      PetscInt rows[kMaxCellDofs<dim>];
      for (int k = 0; k < nc; ++k) rows[k] = spStart + m.cellLocalIndex(e[0], e[1], e[2]) * nc + k;
      ierr = MatSetValues(Sp, nc, rows, nc, rows, es.S, ADD_VALUES);
      if (ierr || !bfbtWeights) return;
      PetscInt vrows[kDofs];
      double vals[kDofs];
      for (int a = 0; a < nen; ++a)
        for (int c = 0; c < dim; ++c) vrows[dim * a + c] = idx[es.vel(a, c)], vals[dim * a + c] = lumped[a];
      ierr = VecSetValues(bfbtMass_, dim * nen, vrows, vals, ADD_VALUES);
  });
  PetscCall(ierr);
  if (iterateNodal) {
    PetscCall(VecRestoreArrayRead(iterateNodal, &iterate));
    PetscCall(DMRestoreLocalVector(m.nodal(), &iterateNodal));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::relativeSpin(std::vector<double> *spin) const {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const PetscInt nc = m.cellDofs();
  spin->assign(m.ownedElements(), 0.0);
  if (spinPenalty_.empty()) PetscFunctionReturn(0);  // no multiplier in the last assembly
  Vec u, p;
  const PetscScalar *cells;
  PetscCall(DMCompositeGetAccess(m.pack(), x_, &u, &p));
  PetscCall(VecGetArrayRead(p, &cells));
  for (PetscInt e = 0; e < m.ownedElements(); ++e)
    if (spinPenalty_[e] > 0) (*spin)[e] = (PetscRealPart(cells[e * nc + m.layout().multiplierComponent()]) - spinHistory_[e]) / (2 * spinPenalty_[e]);
  PetscCall(VecRestoreArrayRead(p, &cells));
  PetscCall(DMCompositeRestoreAccess(m.pack(), x_, &u, &p));
  PetscFunctionReturn(0);
}

// Couple stresses live only where a material has them (bending, penalty). A rotation dof all of
// whose elements lack both has an empty row and column: it is held at phi3 = 0 by a diagonal
// entry of the size of the supported rotation rows (its right-hand side is zero already). So is
// a dof whose row is below kRotationSupport of the largest: one reached only by a few couple-stress
// points at the edge of an element outside the layer (a particle that crossed a fitted
// interface). Such points cannot fix Q2's nine rotation modes beside P1's three multipliers,
// and the null modes they leave made two solves with the same right-hand side differ by O(1)
// (doc/verification.md, "Q2-P1").
PetscErrorCode StokesSystem::holdUnsupportedRotation(Mat A) {
  constexpr double kRotationSupport = 1e-2;
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  Vec diag, hold;
  PetscCall(MatCreateVecs(A, &diag, NULL));
  PetscCall(MatGetDiagonal(A, diag));
  PetscCall(VecDuplicate(diag, &hold));
  PetscCall(VecZeroEntries(hold));
  PetscInt start, xs, nx, ys, ny;
  PetscCall(VecGetOwnershipRange(diag, &start, NULL));
  m.ownedNodes(&xs, &nx, &ys, &ny);
  const PetscScalar *d;
  PetscScalar *h;
  PetscCall(VecGetArrayRead(diag, &d));
  PetscCall(VecGetArray(hold, &h));
  std::vector<PetscInt> rows;  // the owned rotation rows
  for (PetscInt j = ys; j < ys + ny; ++j)
    for (PetscInt i = xs; i < xs + nx; ++i) rows.push_back(m.nodalGlobalIndex(m.localNodeIndex(i, j), 2) - start);
  double local = 0, scale;
  for (PetscInt row : rows) local = std::max(local, (double)PetscAbsScalar(d[row]));
  PetscCallMPI(MPIU_Allreduce(&local, &scale, 1, MPI_DOUBLE, MPI_MAX, m.comm()));
  for (PetscInt row : rows)
    if (PetscAbsScalar(d[row]) <= kRotationSupport * scale) h[row] = scale > 0 ? scale : 1.0;
  PetscCall(VecRestoreArrayRead(diag, &d));
  PetscCall(VecRestoreArray(hold, &h));
  PetscCall(MatDiagonalSet(A, hold, ADD_VALUES));
  PetscCall(VecDestroy(&diag));
  PetscCall(VecDestroy(&hold));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::assemble(const QuadratureSource &quadrature) { return assembleWith<2>(quadrature); }
PetscErrorCode StokesSystem::assemble(const QuadratureSourceT<3> &quadrature) { return assembleWith<3>(quadrature); }

template <int dim> PetscErrorCode StokesSystem::assembleWith(const QuadratureSourceT<dim> &quadrature) {
  PetscFunctionBeginUser;
  PetscCheck(mesh_->dim() == dim, mesh_->comm(), PETSC_ERR_PLIB, "a %d-D quadrature on a %d-D mesh", dim, mesh_->dim());
  PetscCall(PetscLogEventBegin(logEvents().assemble, 0, 0, 0, 0));
  PetscCall(MatZeroEntries(A_));
  PetscCall(MatZeroEntries(Sp_));
  PetscCall(VecZeroEntries(b_));
  if (weightedBFBt()) {
    if (!bfbtMass_) PetscCall(VecDuplicate(x_, &bfbtMass_));
    PetscCall(VecZeroEntries(bfbtMass_));
  }
  PetscCall(assemblyLoop<dim>(A_, b_, Sp_, quadrature));
  PetscCall(MatAssemblyBegin(A_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyBegin(Sp_, MAT_FINAL_ASSEMBLY));
  PetscCall(VecAssemblyBegin(b_));
  PetscCall(MatAssemblyEnd(A_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(Sp_, MAT_FINAL_ASSEMBLY));
  PetscCall(VecAssemblyEnd(b_));
  if (mesh_->layout().rotation) PetscCall(holdUnsupportedRotation(A_));
  if (weightedBFBt()) {
    PetscCall(VecAssemblyBegin(bfbtMass_));
    PetscCall(VecAssemblyEnd(bfbtMass_));
    Vec velocity;
    PetscCall(VecGetSubVector(bfbtMass_, mesh_->velocityIS(), &velocity));
    PetscCall(bfbt_.setWeights(velocity));
    PetscCall(VecRestoreSubVector(bfbtMass_, mesh_->velocityIS(), &velocity));
  }
  PetscCall(PetscLogEventEnd(logEvents().assemble, 0, 0, 0, 0));
  rotationSchurStale_ = true;
  if (nullspace_) {
    PetscCall(MatNullSpaceRemove(nullspace_, b_));
    // -stokes_test_nullspace: verify A n = 0 for every pressure mode (used by the tests).
    PetscBool test = PETSC_FALSE, isNull;
    PetscCall(PetscOptionsGetBool(NULL, NULL, "-stokes_test_nullspace", &test, NULL));
    if (test) {
      PetscCall(MatNullSpaceTest(nullspace_, A_, &isNull));
      PetscCheck(isNull, mesh_->comm(), PETSC_ERR_PLIB, "the pressure null space is not in the kernel of the Stokes matrix");
      PetscCall(PetscPrintf(mesh_->comm(), "pressure null space verified\n"));
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::createJacobian(Mat *J) const {
  PetscFunctionBeginUser;
  PetscCall(MatDuplicate(A_, MAT_DO_NOT_COPY_VALUES, J));
  if (nullspace_) PetscCall(MatSetNullSpace(*J, nullspace_));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::assembleJacobian(const QuadratureSource &quadrature, Mat J) { return assembleJacobianWith<2>(quadrature, J); }
PetscErrorCode StokesSystem::assembleJacobian(const QuadratureSourceT<3> &quadrature, Mat J) { return assembleJacobianWith<3>(quadrature, J); }

template <int dim> PetscErrorCode StokesSystem::assembleJacobianWith(const QuadratureSourceT<dim> &quadrature, Mat J) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(logEvents().assemble, 0, 0, 0, 0));
  PetscCall(MatZeroEntries(J));
  PetscCall(assemblyLoop<dim>(J, NULL, NULL, quadrature));
  PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  if (mesh_->layout().rotation) PetscCall(holdUnsupportedRotation(J));
  PetscCall(PetscLogEventEnd(logEvents().assemble, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

static PetscErrorCode setIfUnset(const char *name, const char *value) {
  PetscBool set;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, NULL, name, &set));
  if (!set) PetscCall(PetscOptionsSetValue(NULL, name, value));
  PetscFunctionReturn(0);
}

// Defaults of the split solvers, entered only where the user gave nothing (so every piece stays
// overridable) and only once the outer PC is known to be a fieldsplit, so that a user who picks
// another PC is not warned about unused options. BoomerAMG on the velocity: HMIS coarsening,
// ext+i interpolation, P_max 4, and one level of aggressive coarsening with 2 paths and strong
// threshold 0.35 - or, for the couple-stress layout, no aggressive coarsening, threshold 0.7 and
// 2 sweeps. Chosen by time (doc/performance.md, "Scalable solver"): the stronger hierarchy halves
// the iterations on layered folds but costs more per iteration, and is slower on solcx, the
// sinker, case 1 and Fig. 6a; on Fig. 6b it is as fast, and its iteration count, unlike that of
// the aggressive hierarchy, does not depend on the number of ranks.
// On the Schur block: Jacobi on Sp ("p") or the rotation Schur preconditioner ("phi_p", a PCSHELL).
// With strips (-stokes_velocity_strips) the velocity split is a multiplicative PCCOMPOSITE of that
// BoomerAMG cycle (sub_0_, the same defaults) and a PCASM on the stiff strips with one ring of
// overlap, each strip solved by LU (sub_1_).
// With -stokes_velocity_mg_levels L it is PCMG on L levels with Galerkin coarse operators and
// PETSc's level defaults (Chebyshev/SOR smoothers, a redundant LU on the coarsest).
static PetscErrorCode insertSplitDefaults(const char *schurSplit, SchurPre pre, bool strips, PetscInt mgLevels) {
  PetscFunctionBeginUser;
  const bool rotation = std::strcmp(schurSplit, "phi_p") == 0;
  PetscCall(setIfUnset("-stokes_fieldsplit_u_ksp_type", "preonly"));
  std::string amgPrefix = "-stokes_fieldsplit_u_";
  if (mgLevels > 0) {
    PetscCall(setIfUnset("-stokes_fieldsplit_u_pc_type", "mg"));
    PetscCall(setIfUnset("-stokes_fieldsplit_u_pc_mg_levels", std::to_string(mgLevels).c_str()));
    PetscCall(setIfUnset("-stokes_fieldsplit_u_pc_mg_galerkin", "both"));
  } else if (strips) {
    PetscCall(setIfUnset("-stokes_fieldsplit_u_pc_type", "composite"));
    PetscCall(setIfUnset("-stokes_fieldsplit_u_pc_composite_type", "multiplicative"));
    PetscCall(setIfUnset("-stokes_fieldsplit_u_pc_composite_pcs", "hypre,asm"));
    PetscCall(setIfUnset("-stokes_fieldsplit_u_sub_1_pc_asm_overlap", "1"));
    PetscCall(setIfUnset("-stokes_fieldsplit_u_sub_1_sub_pc_type", "lu"));
    amgPrefix += "sub_0_";
  } else {
    PetscCall(setIfUnset("-stokes_fieldsplit_u_pc_type", "hypre"));
  }
  const std::string schur = std::string("-stokes_fieldsplit_") + schurSplit;
  PetscCall(setIfUnset((schur + "_ksp_type").c_str(), "preonly"));
  const bool lsc = pre == SchurPre::Lsc;
  PetscCall(setIfUnset((schur + "_pc_type").c_str(), rotation || pre == SchurPre::WBFBt ? "shell" : lsc ? "lsc" : "jacobi"));
  // w-BFBt's K solves: two BoomerAMG V-cycles each. One leaves the sinker's count rank-dependent
  // (89 / 73 on 1 / 2 ranks at 128^2) and fails at 1e8 on 512^2; two cost less than the
  // iterations they save from 512^2 on (doc/performance.md).
  if (pre == SchurPre::WBFBt) {
    char kType[64] = "hypre", kHypre[64] = "boomeramg";
    PetscCall(PetscOptionsGetString(NULL, NULL, "-stokes_fieldsplit_p_bfbt_pc_type", kType, sizeof kType, NULL));
    PetscCall(PetscOptionsGetString(NULL, NULL, "-stokes_fieldsplit_p_bfbt_pc_hypre_type", kHypre, sizeof kHypre, NULL));
    if (std::strcmp(kType, "hypre") == 0 && std::strcmp(kHypre, "boomeramg") == 0)
      PetscCall(setIfUnset("-stokes_fieldsplit_p_bfbt_pc_hypre_boomeramg_max_iter", "2"));
  }
  if (lsc && !rotation) {  // both Poisson solves of LSC: one BoomerAMG V-cycle
    PetscCall(setIfUnset("-stokes_fieldsplit_p_pc_lsc_scale_diag", "true"));
    PetscCall(setIfUnset("-stokes_fieldsplit_p_lsc_pc_type", "hypre"));
  }
  char pcType[64] = "", hypreType[64] = "boomeramg";
  const std::string pcTypeOption = amgPrefix + "pc_type", hypreTypeOption = amgPrefix + "pc_hypre_type";
  PetscCall(PetscOptionsGetString(NULL, NULL, pcTypeOption.c_str(), pcType, sizeof pcType, NULL));
  if (strips && !pcType[0]) std::strcpy(pcType, "hypre");  // the composite's first part, from its pcs list
  PetscCall(PetscOptionsGetString(NULL, NULL, hypreTypeOption.c_str(), hypreType, sizeof hypreType, NULL));
  if (std::strcmp(pcType, "hypre") == 0 && std::strcmp(hypreType, "boomeramg") == 0) {
    static const char *amg[][2] = {{"coarsen_type", "HMIS"}, {"interp_type", "ext+i"}, {"P_max", "4"}};
    static const char *plain[][2] = {{"agg_nl", "1"}, {"agg_num_paths", "2"}, {"strong_threshold", "0.35"}};
    static const char *cosserat[][2] = {{"agg_nl", "0"}, {"strong_threshold", "0.7"}, {"grid_sweeps_all", "2"}};
    const std::string boomer = amgPrefix + "pc_hypre_boomeramg_";
    for (const auto &d : amg) PetscCall(setIfUnset((boomer + d[0]).c_str(), d[1]));
    for (const auto &d : rotation ? cosserat : plain) PetscCall(setIfUnset((boomer + d[0]).c_str(), d[1]));
  }
  PetscFunctionReturn(0);
}

// A preset written for another field layout names splits this system does not have, and PETSc
// would ignore those options silently: one line naming the first such option instead.
static PetscErrorCode checkSplitNames(MPI_Comm comm, const char *schurSplit) {
  PetscFunctionBeginUser;
  std::map<std::string, std::string> options;
  PetscCall(databaseOptions(&options));
  const std::string prefix = "-stokes_fieldsplit_", names[2] = {"u_", std::string(schurSplit) + "_"};
  for (const auto &option : options) {
    const std::string &token = option.first;
    if (token.rfind(prefix, 0) != 0) continue;
    const std::string rest = token.substr(prefix.size());
    PetscCheck(rest.rfind(names[0], 0) == 0 || rest.rfind(names[1], 0) == 0, comm, kInputError,
               "option %s: this system's fieldsplit blocks are \"u\" and \"%s\"%s", token.c_str(), schurSplit,
               std::strcmp(schurSplit, "phi_p") == 0 ? " (the Cosserat rotation is in the Schur block: -stokes_rotation_block velocity restores \"u\", \"p\")"
                                                      : "");
  }
  PetscFunctionReturn(0);
}

bool StokesSystem::rotationInSchur() const {
  const Mesh &m = *mesh_;
  return m.layout().rotation && m.layout().multiplier && rotationBlock_ == RotationBlock::Schur;
}

// Split index sets of the Cosserat layout with the rotation in the Schur block: the velocity
// (vx, vy of every owned node, block size 2 for BoomerAMG) and the Schur block (rotation, then
// every cell dof).
PetscErrorCode StokesSystem::createSplitISs() {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const MPI_Comm comm = m.comm();
  const PetscInt dofs = m.nodalDofs(), nc = m.cellDofs();
  PetscInt nNodal, first, nCell, cellFirst;
  PetscCall(ISGetLocalSize(m.velocityIS(), &nNodal));
  PetscCall(ISGetMinMax(m.velocityIS(), &first, NULL));
  PetscCall(ISGetLocalSize(m.pressureIS(), &nCell));
  PetscCall(ISGetMinMax(m.pressureIS(), &cellFirst, NULL));
  const PetscInt nodes = nNodal / dofs, dim = m.layout().dim, phi = m.layout().rotationComponent();
  std::vector<PetscInt> vel, schur;
  vel.reserve(dim * nodes);
  schur.reserve(nodes + nCell);
  for (PetscInt k = 0; k < nodes; ++k) {
    for (PetscInt d = 0; d < dim; ++d) vel.push_back(first + dofs * k + d);
    schur.push_back(first + dofs * k + phi);
  }
  for (PetscInt k = 0; k < nCell; ++k) schur.push_back(cellFirst + k);
  PetscCall(ISCreateGeneral(comm, (PetscInt)vel.size(), vel.data(), PETSC_COPY_VALUES, &isVelocity_));
  PetscCall(ISSetBlockSize(isVelocity_, dim));
  PetscCall(ISCreateGeneral(comm, (PetscInt)schur.size(), schur.data(), PETSC_COPY_VALUES, &isSchur_));
  IS rotation, multiplier;  // rows of A the rotation Schur preconditioner extracts
  PetscCall(ISCreateStride(comm, nodes, first + phi, dofs, &rotation));
  PetscCall(createCellComponentsIS(comm, nCell / nc, cellFirst, nc, m.layout().multiplierComponent(), m.layout().multiplierDofs(), &multiplier));
  PetscCall(rotationSchur_.create(m, rotation, multiplier, isSchur_));
  PetscCall(ISDestroy(&rotation));
  PetscCall(ISDestroy(&multiplier));
  PetscFunctionReturn(0);
}

// A MUMPS factorisation of the whole system with a pressure null space factors an exactly
// singular matrix: without null-pivot detection the null modes get rounding-level pivots and a
// solve can return them at 1e15 (ve_shear 4 x 8, one step in forty). Right-preconditioned FGMRES
// does not project them out of the preconditioned vectors, so the run then diverges. ICNTL(24) = 1
// makes MUMPS detect the null pivots and return a finite solution; a user's own value is kept.
// MUMPS's default threshold (CNTL(3) = 0: 1e-5 eps |A|) misses the rounding-level pivot in 3 of
// 4 factorisations of the power-law fletcher; 1e-13 |A| finds it in all, and 1e-8 |A| still finds
// no false one (sinker at contrasts 1e-6 ... 1e8 and Q2-P1, solcx, ve_shear, aniso_shear,
// rayleigh_taylor). 1e-10 sits between; more null pivots than pressure modes stop the run.
PetscErrorCode StokesSystem::detectNullPivots(PC pc) {
  PetscFunctionBeginUser;
  PetscBool lu, cholesky, userSet;
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCLU, &lu));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCCHOLESKY, &cholesky));
  PetscCall(PetscOptionsHasName(NULL, NULL, "-stokes_mat_mumps_icntl_24", &userSet));
  if (!nullspace_ || !(lu || cholesky) || userSet) PetscFunctionReturn(0);
  MatSolverType type;
  PetscCall(PCFactorGetMatSolverType(pc, &type));
  if (!type || std::strcmp(type, MATSOLVERMUMPS) != 0) PetscFunctionReturn(0);
  Mat F;
  PetscCall(PCFactorSetUpMatSolverType(pc));
  PetscCall(PCFactorGetMatrix(pc, &F));
  PetscCall(MatMumpsSetIcntl(F, 24, 1));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-stokes_mat_mumps_cntl_3", &mumpsNullPivotThreshold_, &userSet));
  if (!userSet) PetscCall(MatMumpsSetCntl(F, 3, mumpsNullPivotThreshold_));
  mumpsNullPivots_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::configureSolver() {
  PetscFunctionBeginUser;
  PetscCall(checkSolverNumbers(mesh_->comm(), "stokes_"));
  PetscCall(KSPCreate(mesh_->comm(), &ksp_));
  PetscCall(KSPSetOptionsPrefix(ksp_, "stokes_"));
  PetscCall(KSPSetOperators(ksp_, A_, A_));
  // Outer defaults set in code; KSPSetFromOptions below overrides any of them.
  PetscCall(KSPSetType(ksp_, KSPFGMRES));
  PetscCall(KSPSetTolerances(ksp_, 1e-8, PETSC_DEFAULT, PETSC_DEFAULT, 500));
  // Restart 60: the couple-stress fold needs 160-200 iterations and loses 25% more at 30.
  PetscCall(KSPGMRESSetRestart(ksp_, 60));
  PC pc;
  PetscCall(KSPGetPC(ksp_, &pc));
  PetscCall(PCSetType(pc, PCFIELDSPLIT));
  PetscCall(PCFieldSplitSetType(pc, PC_COMPOSITE_SCHUR));
  PetscCall(PCFieldSplitSetSchurFactType(pc, PC_FIELDSPLIT_SCHUR_FACT_UPPER));
  const bool rotation = rotationInSchur();
  const char *schurSplit = rotation ? "phi_p" : "p";
  if (rotation) PetscCall(createSplitISs());
  if (rotation) {
    PetscCall(PCFieldSplitSetIS(pc, "u", isVelocity_));
    PetscCall(PCFieldSplitSetIS(pc, schurSplit, isSchur_));
  } else {
    PetscCall(PCFieldSplitSetIS(pc, "u", mesh_->velocityIS()));
    PetscCall(PCFieldSplitSetIS(pc, schurSplit, mesh_->pressureIS()));
  }
  PetscCall(KSPSetFromOptions(ksp_));
  PetscBool isFieldsplit;
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCFIELDSPLIT, &isFieldsplit));
  if (isFieldsplit) {
    PetscCall(checkSplitNames(mesh_->comm(), schurSplit));
    // LSC only where the "p" split's PC is left to it: a preset that names another PC for "p"
    // (Jacobi in legacy.opts) means the user Schur matrix.
    char pPC[64] = "lsc";
    PetscCall(PetscOptionsGetString(NULL, NULL, "-stokes_fieldsplit_p_pc_type", pPC, sizeof pPC, NULL));
    // With the checkerboard pressure mode (all walls fix both components) LSC's Poisson operator
    // B diag(A)^-1 B^T has it in its kernel too and its AMG stalls (mms with particle quadrature:
    // 500 iterations at 1.3e-8): the mass matrix then, unless the user asked for LSC.
    PetscInt pressureModes = 0;
    if (nullspace_) PetscCall(MatNullSpaceGetVecs(nullspace_, NULL, &pressureModes, NULL));
    const bool lscFits = pressureModes < 2 || schurPreSet_;
    const bool lsc = !rotation && schurPre_ == SchurPre::Lsc && lscFits && std::strcmp(pPC, "lsc") == 0;
    const SchurPre pre = rotation ? SchurPre::Mass : lsc ? SchurPre::Lsc : weightedBFBt() ? SchurPre::WBFBt : SchurPre::Mass;
    PetscCall(insertSplitDefaults(schurSplit, pre, velocityStrips_, velocityMGLevels_));
    // The user Schur preconditioner only takes effect when set after the Schur type is known
    // (doc/design.md); it is skipped when the user chose another one. The rotation Schur
    // preconditioner builds its own operators (from A and Sp): its Pmat is just A11.
    PetscBool userPre;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-stokes_pc_fieldsplit_schur_precondition", &userPre));
    if (!userPre) {
      if (rotation) PetscCall(PCFieldSplitSetSchurPre(pc, PC_FIELDSPLIT_SCHUR_PRE_A11, NULL));
      else if (lsc || pre == SchurPre::WBFBt) PetscCall(PCFieldSplitSetSchurPre(pc, PC_FIELDSPLIT_SCHUR_PRE_SELF, NULL));
      else PetscCall(PCFieldSplitSetSchurPre(pc, PC_FIELDSPLIT_SCHUR_PRE_USER, Sp_));
    }
  }
  PetscCall(detectNullPivots(pc));
  solverConfigured_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode StokesOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  const char *rules[] = {"one_point", "full"}, *forms[] = {"mixed", "penalty"};
  PetscInt rule = penaltyQuadrature == PenaltyQuadrature::Full ? 1 : 0, form = penaltyForm == PenaltyForm::Penalty ? 1 : 0;
  PetscOptionsBegin(comm, NULL, "Stokes discretisation options", NULL);
  PetscCall(LaminaOptionsEList("-cosserat_penalty_quadrature", "Cosserat penalty terms: element centre or full rule", NULL, rules, 2, rules[rule], &rule, NULL));
  PetscCall(LaminaOptionsEList("-cosserat_penalty_form", "One-point penalty: mixed (a multiplier per element) or a plain penalty stiffness", NULL,
                              forms, 2, forms[form], &form, NULL));
  PetscOptionsEnd();
  penaltyQuadrature = rule == 1 ? PenaltyQuadrature::Full : PenaltyQuadrature::OnePoint;
  penaltyForm = form == 1 ? PenaltyForm::Penalty : PenaltyForm::Mixed;
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::archive(Archive &ar) {
  PetscFunctionBeginUser;
  Vec u, p;
  PetscCall(DMCompositeGetAccess(mesh_->pack(), x_, &u, &p));
  PetscCall(ar.vec("stokes/nodal", u));
  PetscCall(ar.vec("stokes/cells", p));
  PetscCall(DMCompositeRestoreAccess(mesh_->pack(), x_, &u, &p));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  PetscCall(KSPView(ksp_, viewer));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::setInitialGuess(Vec guess) {
  PetscFunctionBeginUser;
  if (!guess_) PetscCall(VecDuplicate(x_, &guess_));
  PetscCall(VecCopy(guess, guess_));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::prepareSolver() {
  PetscFunctionBeginUser;
  if (!solverConfigured_) PetscCall(configureSolver());
  if (weightedBFBt() && !bfbt_.attached()) {  // the shell goes on before the nonlinear solver's first set-up
    PetscCall(KSPSetUp(ksp_));
    PetscCall(setUpBFBt());
  }
  PetscCall(KSPSetReusePreconditioner(ksp_, PETSC_FALSE));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::projectUpdates(bool on) {
  PetscFunctionBeginUser;
  if (nullspace_) PetscCall(KSPSetPostSolve(ksp_, on ? projectPressureModes : NULL, on ? this : NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::projectPressureModes(KSP ksp, Vec, Vec x, void *ctx) {
  PetscFunctionBeginUser;
  const StokesSystem &stokes = *static_cast<StokesSystem *>(ctx);
  PetscCall(MatNullSpaceRemove(stokes.nullspace_, x));
  if (stokes.mumpsNullPivots_) {
    // More null pivots than pressure modes: MUMPS dropped a true pivot and the answer is wrong.
    PC pc;
    Mat F;
    PetscInt found, modes;
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCFactorGetMatrix(pc, &F));
    PetscCall(MatMumpsGetInfog(F, 28, &found));
    PetscCall(MatNullSpaceGetVecs(stokes.nullspace_, NULL, &modes, NULL));
    PetscCheck(found <= modes, PetscObjectComm((PetscObject)ksp), PETSC_ERR_NOT_CONVERGED,
               "MUMPS found %" PetscInt_FMT " null pivots where the system has %" PetscInt_FMT " pressure modes: lower option -stokes_mat_mumps_cntl_3 (now %g)", found, modes,
               (double)stokes.mumpsNullPivotThreshold_);
  }

  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::fixPressureConstant(Vec x) const {
  PetscFunctionBeginUser;
  if (nullspace_) {
    PetscCall(MatNullSpaceRemove(nullspace_, x));
    PetscCall(removePressureMean(x));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::solve(SolveReport *report) {
  PetscFunctionBeginUser;
  if (!solverConfigured_) PetscCall(configureSolver());
  // A matrix known to be unchanged keeps its preconditioner (AMG hierarchy, LU factors).
  PetscCall(KSPSetReusePreconditioner(ksp_, reusePreconditioner_ ? PETSC_TRUE : PETSC_FALSE));
  PetscCall(KSPSetUp(ksp_));  // separately, so -log_view splits set-up from iterations
  if (rotationInSchur() && !reusePreconditioner_) PetscCall(setUpRotationSchur());
  if (weightedBFBt() && !bfbt_.attached()) PetscCall(setUpBFBt());
  if (velocityStrips_ && !reusePreconditioner_) PetscCall(setUpStrips());
  if (velocityMGLevels_ > 0 && !velocityMGSet_) PetscCall(setUpVelocityMG());
  if (!r_) PetscCall(VecDuplicate(b_, &r_));
  PetscReal rtol, atol, dtol, bnorm, r0norm, rnorm, xnorm;
  PetscInt maxIt;
  PetscCall(KSPGetTolerances(ksp_, &rtol, &atol, &dtol, &maxIt));
  PetscCall(VecNorm(b_, NORM_2, &bnorm));
  r0norm = bnorm;  // what rtol is relative to
  // A guess (a background flow): rtol acts on its residual, which can put rtol |r0| below the
  // round-off of |b|: the solve stops there (1e-14 |b|, or the user's atol if larger).
  const PetscReal floorAtol = guess_ ? std::max(atol, 1e-14 * bnorm) : atol;
  if (guess_) {
    PetscCall(VecCopy(guess_, x_));
    PetscCall(KSPSetInitialGuessNonzero(ksp_, PETSC_TRUE));
    PetscCall(KSPConvergedDefaultSetUIRNorm(ksp_));
    PetscCall(MatMult(A_, x_, r_));
    PetscCall(VecAYPX(r_, -1.0, b_));
    PetscCall(VecNorm(r_, NORM_2, &r0norm));
    PetscCall(KSPSetTolerances(ksp_, rtol, floorAtol, dtol, maxIt));
  }
  PetscCall(KSPSolve(ksp_, b_, x_));
  if (guess_) PetscCall(KSPSetTolerances(ksp_, rtol, atol, dtol, maxIt));  // the user's again
  PetscCall(KSPGetIterationNumber(ksp_, &report->iterations));
  PetscCall(KSPGetResidualNorm(ksp_, &report->residual));
  PetscCall(KSPGetConvergedReason(ksp_, &report->reason));
  PetscCall(VecNorm(x_, NORM_2, &xnorm));
  report->finite = !PetscIsInfOrNanReal(xnorm);
  PetscCall(MatMult(A_, x_, r_));
  PetscCall(VecAYPX(r_, -1.0, b_));
  PetscCall(VecNorm(r_, NORM_2, &rnorm));
  report->trueResidual = bnorm > 0 ? rnorm / bnorm : rnorm;
  report->tolerance = bnorm > 0 ? std::max(rtol * r0norm, floorAtol) / bnorm : std::max(atol, rtol);
  if (report->reason <= 0) PetscFunctionReturn(0);
  if (nullspace_) {
    PetscCall(MatNullSpaceRemove(nullspace_, x_));
    PetscCall(removePressureMean(x_));
  }
  PetscFunctionReturn(0);
}

// The PC of the outer fieldsplit's first (velocity) or last (Schur) split; null when the outer
// PC is not a fieldsplit (the user chose another).
static PetscErrorCode splitPC(KSP ksp, bool last, PC *split) {
  PetscFunctionBeginUser;
  *split = nullptr;
  PC pc;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscBool isFieldsplit;
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCFIELDSPLIT, &isFieldsplit));
  if (!isFieldsplit) PetscFunctionReturn(0);
  KSP *sub;
  PetscInt n;
  PetscCall(PCFieldSplitGetSubKSP(pc, &n, &sub));
  PetscCall(KSPGetPC(sub[last ? n - 1 : 0], split));
  PetscCall(PetscFree(sub));
  PetscFunctionReturn(0);
}

// The strips on the velocity split's ASM (after KSPSetUp, which made the split's KSP; its PC is
// set up at the solve's first application).
PetscErrorCode StokesSystem::setUpStrips() {
  PetscFunctionBeginUser;
  PC velocityPC;
  PetscCall(splitPC(ksp_, false, &velocityPC));
  if (!velocityPC) PetscFunctionReturn(0);
  PetscCall(strips_.attach(*mesh_, velocityPC, velocitySplitDofs(), elementViscosity_, stripContrast_));
  PetscFunctionReturn(0);
}

// The velocity multigrid's interpolations: a DMDA with the nodal DM's grid and decomposition
// and the velocity split's dofs per node (its rows are the split's, in the same order),
// coarsened level by level. Index-space (bilinear / trilinear) interpolation, so a graded or
// moving mesh keeps it; the Galerkin products follow the operator at every set-up.
PetscErrorCode StokesSystem::setUpVelocityMG() {
  PetscFunctionBeginUser;
  velocityMGSet_ = true;
  PC velocityPC;
  PetscCall(splitPC(ksp_, false, &velocityPC));
  PetscBool isMG = PETSC_FALSE;
  if (velocityPC) PetscCall(PetscObjectTypeCompare((PetscObject)velocityPC, PCMG, &isMG));
  if (!isMG) PetscFunctionReturn(0);  // the user chose another velocity PC
  PetscInt levels;
  PetscCall(PCMGGetLevels(velocityPC, &levels));
  const DM nodal = mesh_->nodal();
  PetscInt dim, M, N, P, m, n, p;
  DMBoundaryType bx, by, bz;
  PetscCall(DMDAGetInfo(nodal, &dim, &M, &N, &P, &m, &n, &p, NULL, NULL, &bx, &by, &bz, NULL));
  const PetscInt *lx, *ly, *lz;
  PetscCall(DMDAGetOwnershipRanges(nodal, &lx, &ly, &lz));
  const PetscInt uDofs = velocitySplitDofs();
  std::vector<DM> dm((size_t)levels, nullptr);
  if (dim == 2) PetscCall(DMDACreate2d(mesh_->comm(), bx, by, DMDA_STENCIL_BOX, M, N, m, n, uDofs, 1, lx, ly, &dm[levels - 1]));
  else PetscCall(DMDACreate3d(mesh_->comm(), bx, by, bz, DMDA_STENCIL_BOX, M, N, P, m, n, p, uDofs, 1, lx, ly, lz, &dm[levels - 1]));
  PetscCall(DMSetUp(dm[levels - 1]));
  for (PetscInt l = levels - 1; l > 0; --l) PetscCall(DMCoarsen(dm[l], mesh_->comm(), &dm[l - 1]));
  for (PetscInt l = 1; l < levels; ++l) {
    Mat interpolation;
    PetscCall(DMCreateInterpolation(dm[l - 1], dm[l], &interpolation, NULL));
    PetscCall(PCMGSetInterpolation(velocityPC, l, interpolation));
    PetscCall(MatDestroy(&interpolation));
  }
  for (DM &d : dm) PetscCall(DMDestroy(&d));
  PetscFunctionReturn(0);
}

// The Schur split's PC if it is a PCSHELL (Lamina's own), else null (the user chose another).
static PetscErrorCode schurShell(KSP ksp, PC *shell) {
  PetscFunctionBeginUser;
  PetscCall(splitPC(ksp, true, shell));
  PetscBool isShell = PETSC_FALSE;
  if (*shell) PetscCall(PetscObjectTypeCompare((PetscObject)*shell, PCSHELL, &isShell));
  if (!isShell) *shell = nullptr;
  PetscFunctionReturn(0);
}

// The rotation Schur preconditioner on the Schur block's PC when that is a PCSHELL (the
// default), refreshed after every assembly.
PetscErrorCode StokesSystem::setUpRotationSchur() {
  PetscFunctionBeginUser;
  PC schurPC;
  PetscCall(schurShell(ksp_, &schurPC));
  if (!schurPC) PetscFunctionReturn(0);
  if (rotationSchurStale_) PetscCall(rotationSchur_.update(A_, Sp_));
  rotationSchurStale_ = false;
  PetscCall(rotationSchur_.attach(schurPC));
  PetscFunctionReturn(0);
}

// w-BFBt on the Schur split when that is a PCSHELL, once (after KSPSetUp made the split; its own
// set-up then follows the split's operator), with the pressure part of the null space.
PetscErrorCode StokesSystem::setUpBFBt() {
  PetscFunctionBeginUser;
  PC schurPC;
  PetscCall(schurShell(ksp_, &schurPC));
  if (!schurPC) PetscFunctionReturn(0);
  if (nullspace_) {
    const Vec *modes;
    PetscInt n;
    PetscCall(MatNullSpaceGetVecs(nullspace_, NULL, &n, &modes));
    std::vector<Vec> pressure((size_t)n);
    for (PetscInt k = 0; k < n; ++k) {
      Vec sub;
      PetscCall(VecGetSubVector(modes[k], mesh_->pressureIS(), &sub));
      PetscCall(VecDuplicate(sub, &pressure[k]));
      PetscCall(VecCopy(sub, pressure[k]));
      PetscCall(VecRestoreSubVector(modes[k], mesh_->pressureIS(), &sub));
    }
    // The modes live on the pressure alone, so their restrictions stay orthonormal.
    MatNullSpace pressureModes;
    PetscCall(MatNullSpaceCreate(mesh_->comm(), PETSC_FALSE, n, pressure.data(), &pressureModes));
    PetscCall(bfbt_.setNullSpace(pressureModes));
    PetscCall(MatNullSpaceDestroy(&pressureModes));
    for (Vec &v : pressure) PetscCall(VecDestroy(&v));
  }
  PetscCall(bfbt_.attach(schurPC));
  PetscFunctionReturn(0);
}

// The integrals of p_h and of 1 over the owned elements.
template <int dim> PetscErrorCode StokesSystem::pressureMean(const PetscScalar *pa, double sums[2]) const {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const ElementTypeT<dim> &el = m.elementType<dim>();
  const int np = el.pressureDofsPerElement(), nc = (int)m.cellDofs();
  PetscInt nodes[kMaxNodes<dim>];
  double X[kMaxNodes<dim>][dim], Np[kMaxPressure<dim>];
  m.forOwnedElements([&](const PetscInt e[3]) {
    m.template elementGeometry<dim>(e, nodes, X);
    for (const ReferencePointT<dim> &q : el.errorRule()) {
      kernels::PointGeometryT<dim> g;
      kernels::mapPoint(el, X, q.xi, g);
      el.pressureBasis(q.xi, Np);
      double ph = 0;
      for (int k = 0; k < np; ++k) ph += Np[k] * PetscRealPart(pa[m.cellLocalIndex(e[0], e[1], e[2]) * nc + k]);
      sums[0] += q.weight * g.detJ * ph;
      sums[1] += q.weight * g.detJ;
    }
  });
  PetscFunctionReturn(0);
}

// Shifts the pressure to zero area-weighted mean: the reported pressure is unique.
PetscErrorCode StokesSystem::removePressureMean(Vec x) const {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  Vec u, p;
  PetscCall(DMCompositeGetAccess(m.pack(), x, &u, &p));
  PetscScalar *pa;
  PetscCall(VecGetArray(p, &pa));
  const int nc = (int)m.cellDofs();
  double local[2] = {0, 0}, global[2];
  if (m.dim() == 2) PetscCall(pressureMean<2>(pa, local));
  else PetscCall(pressureMean<3>(pa, local));
  PetscCall(MPIU_Allreduce(local, global, 2, MPI_DOUBLE, MPI_SUM, m.comm()));
  // Constant pressure: shift the coefficient of the constant basis function only.
  const double mean = global[0] / global[1];
  for (PetscInt e = 0; e < m.ownedElements(); ++e) pa[e * nc] -= mean;
  PetscCall(VecRestoreArray(p, &pa));
  PetscCall(DMCompositeRestoreAccess(m.pack(), x, &u, &p));
  PetscFunctionReturn(0);
}

template <int dim>
void StokesSystem::evaluate(const PetscScalar *localVelocity, const PetscScalar *cellPressure, const PetscInt e[3], const double xi[dim], double x[dim],
                            double u[dim], double *p, double *detJ) const {
  const Mesh &m = *mesh_;
  const ElementTypeT<dim> &el = m.elementType<dim>();
  PetscInt nodes[kMaxNodes<dim>];
  double X[kMaxNodes<dim>][dim], Np[kMaxPressure<dim>];
  m.elementGeometry<dim>(e, nodes, X);
  kernels::PointGeometryT<dim> g;
  kernels::mapPoint(el, X, xi, g);
  for (int d = 0; d < dim; ++d) x[d] = g.x[d], u[d] = 0;
  if (detJ) *detJ = g.detJ;
  const PetscInt dofs = m.nodalDofs();
  for (int a = 0; a < el.nodesPerElement(); ++a)
    for (int d = 0; d < dim; ++d) u[d] += g.N[a] * PetscRealPart(localVelocity[dofs * nodes[a] + d]);
  el.pressureBasis(xi, Np);
  const int np = el.pressureDofsPerElement(), nc = (int)m.cellDofs();
  *p = 0;
  for (int k = 0; k < np; ++k) *p += Np[k] * PetscRealPart(cellPressure[m.cellLocalIndex(e[0], e[1], e[2]) * nc + k]);
}
template void StokesSystem::evaluate<2>(const PetscScalar *, const PetscScalar *, const PetscInt[3], const double[2], double[2], double[2], double *, double *) const;
template void StokesSystem::evaluate<3>(const PetscScalar *, const PetscScalar *, const PetscInt[3], const double[3], double[3], double[3], double *, double *) const;

// Runs body(ghosted local velocity, owned cell values) on the current solution.
PetscErrorCode StokesSystem::withSolution(const std::function<PetscErrorCode(const PetscScalar *, const PetscScalar *)> &body) const {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  Vec u, p, uLocal;
  PetscCall(DMCompositeGetAccess(m.pack(), x_, &u, &p));
  PetscCall(DMGetLocalVector(m.nodal(), &uLocal));
  PetscCall(DMGlobalToLocal(m.nodal(), u, INSERT_VALUES, uLocal));
  const PetscScalar *ua, *pa;
  PetscCall(VecGetArrayRead(uLocal, &ua));
  PetscCall(VecGetArrayRead(p, &pa));
  PetscCall(body(ua, pa));
  PetscCall(VecRestoreArrayRead(uLocal, &ua));
  PetscCall(VecRestoreArrayRead(p, &pa));
  PetscCall(DMRestoreLocalVector(m.nodal(), &uLocal));
  PetscCall(DMCompositeRestoreAccess(m.pack(), x_, &u, &p));
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::elementBalance(std::vector<double> *divergence, std::vector<double> *pressure,
                                           std::vector<double> *area) const {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  const ElementType &el = m.element();
  PetscCall(withSolution([&](const PetscScalar *ua, const PetscScalar *pa) -> PetscErrorCode {
    PetscFunctionBeginUser;
    divergence->assign(m.ownedElements(), 0.0);
    pressure->assign(m.ownedElements(), 0.0);
    area->assign(m.ownedElements(), 0.0);
    PetscInt nodes[kMaxElementNodes];
    double X[kMaxElementNodes][2], Np[kMaxPressureDofs];
    const PetscInt dofs = m.nodalDofs();
    const int np = el.pressureDofsPerElement(), nc = (int)m.cellDofs();
    for (PetscInt ej = m.ey0(); ej < m.ey1(); ++ej)
      for (PetscInt ei = m.ex0(); ei < m.ex1(); ++ei) {
        const PetscInt e = m.cellLocalIndex(ei, ej);
        m.elementGeometry(ei, ej, nodes, X);
        for (const ReferencePoint &q : el.errorRule()) {
          kernels::PointGeometry g;
          kernels::mapPoint(el, X, q.xi, g);
          el.pressureBasis(q.xi, Np);
          const double w = q.weight * g.detJ;
          double div = 0, ph = 0;
          for (int a = 0; a < el.nodesPerElement(); ++a)
            div += g.dNdx[a][0] * PetscRealPart(ua[dofs * nodes[a]]) + g.dNdx[a][1] * PetscRealPart(ua[dofs * nodes[a] + 1]);
          for (int k = 0; k < np; ++k) ph += Np[k] * PetscRealPart(pa[e * nc + k]);
          (*divergence)[e] += w * div;
          (*pressure)[e] += w * ph;
          (*area)[e] += w;
        }
      }
    PetscFunctionReturn(0);
  }));
  PetscFunctionReturn(0);
}

// Over the error-rule points of the owned elements: the velocity error squared, and, with
// d = p_h - p, the integrals of d, of d^2 and of 1.
template <int dim>
PetscErrorCode StokesSystem::errorSums(const ExactFn &exact, const PetscScalar *ua, const PetscScalar *pa, double sums[4]) const {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  m.forOwnedElements([&](const PetscInt e[3]) {
    for (const ReferencePointT<dim> &q : m.elementType<dim>().errorRule()) {
      double x[dim], uh[dim], ph, ue[dim], pe, detJ;
      evaluate<dim>(ua, pa, e, q.xi, x, uh, &ph, &detJ);
      exact(x, ue, &pe);
      const double w = q.weight * detJ, d = ph - pe;
      double du = 0;
      for (int c = 0; c < dim; ++c) du += (uh[c] - ue[c]) * (uh[c] - ue[c]);
      sums[0] += w * du;
      sums[1] += w * d;
      sums[2] += w * d * d;
      sums[3] += w;
    }
  });
  PetscFunctionReturn(0);
}

PetscErrorCode StokesSystem::errorNorms(const ExactFn &exact, PetscReal *uL2, PetscReal *pL2) const {
  PetscFunctionBeginUser;
  const Mesh &m = *mesh_;
  PetscCall(PetscLogEventBegin(logEvents().errorNorms, 0, 0, 0, 0));
  PetscReal norms[2];
  PetscCall(withSolution([&](const PetscScalar *ua, const PetscScalar *pa) -> PetscErrorCode {
    PetscFunctionBeginUser;
    // One pass: the error with both means removed (closed box) is int d^2 - (int d)^2 / area.
    double sums[4] = {0, 0, 0, 0}, g[4];  // u error^2, d, d^2, area
    if (m.dim() == 2) PetscCall(errorSums<2>(exact, ua, pa, sums));
    else PetscCall(errorSums<3>(exact, ua, pa, sums));
    PetscCall(MPIU_Allreduce(sums, g, 4, MPI_DOUBLE, MPI_SUM, m.comm()));
    const double gerr[2] = {g[0], closed_ ? std::max(g[2] - g[1] * g[1] / g[3], 0.0) : g[2]};
    norms[0] = std::sqrt(gerr[0]);
    norms[1] = std::sqrt(gerr[1]);
    PetscFunctionReturn(0);
  }));
  *uL2 = norms[0];
  *pL2 = norms[1];
  PetscCall(PetscLogEventEnd(logEvents().errorNorms, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

} // namespace lamina
