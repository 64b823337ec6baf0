// Benchmark reference: one BoomerAMG-preconditioned CG solve (rtol 1e-8) of a Q1 vector Laplacian
// (dim dofs per node, Dirichlet walls) on the same grid as a Lamina run, 2-D or 3-D (-mz > 0).
// The cost floor a Stokes solve on that grid is compared with (scripts/bench/solcx_vs_ex43.py,
// scripts/bench/fold_3d.py). Not part of lamina.
#include <petscdmda.h>
#include <petscksp.h>

#include <vector>

static const char help[] = "Vector Laplacian + BoomerAMG reference solve. Options: -mx -my [-mz] (elements), -lx -ly [-lz] (box lengths).\n";

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscInt m[3] = {256, 256, 0};
  PetscReal len[3] = {1, 1, 1};
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-mx", &m[0], NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-my", &m[1], NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-mz", &m[2], NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-lx", &len[0], NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-ly", &len[1], NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-lz", &len[2], NULL));
  const int dim = m[2] > 0 ? 3 : 2, nen = 1 << dim;
  if (dim == 2) m[2] = 0;
  DM da;
  if (dim == 2)
    PetscCall(DMDACreate2d(PETSC_COMM_WORLD, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, m[0] + 1, m[1] + 1, PETSC_DECIDE, PETSC_DECIDE, 2, 1, NULL, NULL, &da));
  else
    PetscCall(DMDACreate3d(PETSC_COMM_WORLD, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, m[0] + 1, m[1] + 1, m[2] + 1, PETSC_DECIDE,
                           PETSC_DECIDE, PETSC_DECIDE, 3, 1, NULL, NULL, NULL, &da));
  PetscCall(DMSetUp(da));
  Mat A;
  PetscCall(DMCreateMatrix(da, &A));
  // Element Laplacian of a Q1 box element with sides h: the sum over axes of K_a (x) M_b (x) M_c,
  // 1-D K = [1 -1; -1 1] / h and M = h [2 1; 1 2] / 6 (nodes x fastest).
  double h[3], K1[3][2][2], M1[3][2][2];
  for (int a = 0; a < dim; ++a) {
    h[a] = len[a] / m[a];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) K1[a][i][j] = (i == j ? 1 : -1) / h[a], M1[a][i][j] = h[a] * (i == j ? 2 : 1) / 6;
  }
  double Ke[8][8];
  for (int p = 0; p < nen; ++p)
    for (int q = 0; q < nen; ++q) {
      Ke[p][q] = 0;
      for (int a = 0; a < dim; ++a) {
        double t = 1;
        for (int b = 0; b < dim; ++b) t *= (a == b ? K1 : M1)[b][(p >> b) & 1][(q >> b) & 1];
        Ke[p][q] += t;
      }
    }
  PetscInt s[3] = {0, 0, 0}, n[3] = {1, 1, 1};
  PetscCall(DMDAGetCorners(da, &s[0], &s[1], &s[2], &n[0], &n[1], &n[2]));
  // Each rank adds the elements whose last node it owns.
  for (PetscInt k = PetscMax(s[2] - 1, 0); k < (dim == 3 ? PetscMin(s[2] + n[2], m[2]) : 1); ++k)
    for (PetscInt j = PetscMax(s[1] - 1, 0); j < PetscMin(s[1] + n[1], m[1]); ++j)
      for (PetscInt i = PetscMax(s[0] - 1, 0); i < PetscMin(s[0] + n[0], m[0]); ++i) {
        const PetscInt last[3] = {i + 1, j + 1, k + 1};
        bool owner = true;
        for (int a = 0; a < dim; ++a) owner = owner && last[a] >= s[a] && last[a] < s[a] + n[a];
        if (!owner) continue;
        const int nd = dim * nen;
        MatStencil st[24];
        PetscScalar K[24 * 24] = {};  // nd x nd, row-major
        for (int a = 0; a < nen; ++a)
          for (int c = 0; c < dim; ++c) {
            st[dim * a + c] = MatStencil{dim == 3 ? k + ((a >> 2) & 1) : 0, j + ((a >> 1) & 1), i + (a & 1), c};
            for (int b = 0; b < nen; ++b) K[(dim * a + c) * nd + dim * b + c] = Ke[a][b];
          }
        PetscCall(MatSetValuesStencil(A, nd, st, nd, st, K, ADD_VALUES));
      }
  PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  std::vector<MatStencil> wall;
  for (PetscInt k = s[2]; k < s[2] + n[2]; ++k)
    for (PetscInt j = s[1]; j < s[1] + n[1]; ++j)
      for (PetscInt i = s[0]; i < s[0] + n[0]; ++i)
        if (i == 0 || j == 0 || i == m[0] || j == m[1] || (dim == 3 && (k == 0 || k == m[2])))
          for (PetscInt c = 0; c < dim; ++c) wall.push_back({k, j, i, c});
  Vec x, b;
  PetscCall(DMCreateGlobalVector(da, &x));
  PetscCall(VecDuplicate(x, &b));
  PetscRandom rnd;
  PetscCall(PetscRandomCreate(PETSC_COMM_WORLD, &rnd));
  PetscCall(VecSetRandom(b, rnd));
  PetscCall(PetscRandomDestroy(&rnd));
  PetscCall(VecZeroEntries(x));
  PetscCall(MatZeroRowsColumnsStencil(A, (PetscInt)wall.size(), wall.data(), 1.0, x, b));
  KSP ksp;
  PetscCall(KSPCreate(PETSC_COMM_WORLD, &ksp));
  PetscCall(KSPSetOperators(ksp, A, A));
  PetscCall(KSPSetType(ksp, KSPCG));
  PetscCall(KSPSetTolerances(ksp, 1e-8, PETSC_DEFAULT, PETSC_DEFAULT, 200));
  PC pc;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCHYPRE));
  PetscCall(KSPSetFromOptions(ksp));
  PetscCall(KSPSetUp(ksp));
  PetscCall(KSPSolve(ksp, b, x));
  PetscInt its;
  PetscCall(KSPGetIterationNumber(ksp, &its));
  if (dim == 2) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "vector Laplacian %" PetscInt_FMT "^2: iterations %" PetscInt_FMT "\n", m[0], its));
  else PetscCall(PetscPrintf(PETSC_COMM_WORLD, "vector Laplacian %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT ": iterations %" PetscInt_FMT "\n", m[0], m[1], m[2], its));
  PetscCall(KSPDestroy(&ksp));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&b));
  PetscCall(MatDestroy(&A));
  PetscCall(DMDestroy(&da));
  PetscCall(PetscFinalize());
  return 0;
}
