// Benchmark reference: one BoomerAMG-preconditioned CG solve (rtol 1e-8) of a Q1 vector Laplacian
// (2 dofs per node, Dirichlet walls) on the same grid as a Lamina run. The cost floor a Stokes
// solve on that grid is compared with (scripts/bench/solcx_vs_ex43.py). Not part of lamina.
#include <petscdmda.h>
#include <petscksp.h>

#include <vector>

static const char help[] = "Vector Laplacian + BoomerAMG reference solve. Options: -mx -my.\n";

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscInt mx = 256, my = 256;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-mx", &mx, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-my", &my, NULL));
  DM da;
  PetscCall(DMDACreate2d(PETSC_COMM_WORLD, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, mx + 1, my + 1,
                         PETSC_DECIDE, PETSC_DECIDE, 2, 1, NULL, NULL, &da));
  PetscCall(DMSetUp(da));
  Mat A;
  PetscCall(DMCreateMatrix(da, &A));
  // Element Laplacian of a square Q1 element (independent of h in 2D), nodes (0,0),(1,0),(0,1),(1,1).
  const PetscScalar Kq[4][4] = {{4, -1, -1, -2}, {-1, 4, -2, -1}, {-1, -2, 4, -1}, {-2, -1, -1, 4}};
  PetscInt xs, ys, nx, ny;
  PetscCall(DMDAGetCorners(da, &xs, &ys, NULL, &nx, &ny, NULL));
  for (PetscInt j = PetscMax(ys - 1, 0); j < PetscMin(ys + ny, my); ++j)
    for (PetscInt i = PetscMax(xs - 1, 0); i < PetscMin(xs + nx, mx); ++i) {
      if (i + 1 < xs || j + 1 < ys) continue;
      // Each rank adds the elements whose upper-right node it owns.
      if (!(i + 1 >= xs && i + 1 < xs + nx && j + 1 >= ys && j + 1 < ys + ny)) continue;
      MatStencil st[8];
      PetscScalar K[8][8] = {};
      for (PetscInt a = 0; a < 4; ++a)
        for (PetscInt c = 0; c < 2; ++c) {
          st[2 * a + c].i = i + a % 2;
          st[2 * a + c].j = j + a / 2;
          st[2 * a + c].c = c;
          for (PetscInt b = 0; b < 4; ++b) K[2 * a + c][2 * b + c] = Kq[a][b] / 6.0;
        }
      PetscCall(MatSetValuesStencil(A, 8, st, 8, st, &K[0][0], ADD_VALUES));
    }
  PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  std::vector<MatStencil> wall;
  for (PetscInt j = ys; j < ys + ny; ++j)
    for (PetscInt i = xs; i < xs + nx; ++i)
      if (i == 0 || j == 0 || i == mx || j == my)
        for (PetscInt c = 0; c < 2; ++c) wall.push_back({0, j, i, c});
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
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "vector Laplacian %" PetscInt_FMT "^2: iterations %" PetscInt_FMT "\n", mx, its));
  PetscCall(KSPDestroy(&ksp));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&b));
  PetscCall(MatDestroy(&A));
  PetscCall(DMDestroy(&da));
  PetscCall(PetscFinalize());
  return 0;
}
