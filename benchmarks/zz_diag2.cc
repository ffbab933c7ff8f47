#include <cstdio>
#include <cstdlib>
#include <iostream>
#include "dlm/constrained_rhs.h"
#include "dlm/stepper.h"
#include "problems/problem_registry.h"
using namespace dlm;
Matrix DQ(SteppedRhs& rhs, double t, const Vector& y) {
  int n = y.size(); Vector f(n), f2(n), yp(n); Matrix J(n,n);
  rhs.Evaluate(t, y.data(), f.data());
  for (int j=0;j<n;++j){ yp=y; double e=1.5e-8*std::max(1.0,std::abs(y[j])); yp[j]+=e; rhs.Evaluate(t, yp.data(), f2.data()); J.col(j)=(f2-f)/e; }
  return J;
}
int main(int argc, char** argv) {
  ProblemInstance inst = MakeProblem(FindProblem(argv[1]), {});
  Vector y0 = inst.StartState(inst.x0, inst.y0);
  int n = y0.size();
  if (argc > 7) {
    auto r = MakeConstrainedRhs(*inst.mechanical, MultiplierOptions());
    StepperOptions o; o.kind = StepperKind::kErkAdaptive; o.method = "merson"; o.rtol = 1e-10; o.atol = 1e-12;
    auto st = MakeStepper(r.get(), o);
    double te = atof(argv[7]);
    st->Run(0.0, y0, te, te, [&](long, double, const double* s) { y0 = Eigen::Map<const Vector>(s, n); });
  }
  double g = atof(argv[2]);
  auto rhs = MakeConstrainedRhs(*inst.mechanical, MultiplierOptions());
  rhs->set_corrector_coupling(atoi(argv[3]));
  // Free Jacobian
  rhs->SuspendCompensation();
  Matrix Ju = DQ(*rhs, 0.0, y0);
  Vector f0(n); rhs->Evaluate(0.0, y0.data(), f0.data());
  // a such that y0 is (nearly) the corrector solution: a = y0 - g f0
  for (double gg : {g, 1.2*g, 2*g}) {
    Vector a = y0 - gg*f0;
    rhs->SetCorrector(gg, a.data());
    Matrix Jc = DQ(*rhs, 0.0, y0);
    printf("gamma %g: |gamma Ju| %.3g |gamma Jc| %.3g |gamma (Jc - Ju)| %.3g\n", gg, (gg*Ju).lpNorm<Eigen::Infinity>(), (gg*Jc).lpNorm<Eigen::Infinity>(), (gg*(Jc-Ju)).lpNorm<Eigen::Infinity>());
  }
  double pert = argc > 5 ? atof(argv[5]) : 0.0;
  Vector noise = Vector::Random(n).cwiseProduct(y0.cwiseAbs() + Vector::Ones(n)) * pert;
  Vector a = y0 - g*f0 + noise; rhs->SetCorrector(g, a.data()); Matrix J1 = DQ(*rhs,0.0,y0);
  { Vector a0 = y0 - g*f0; rhs->SetCorrector(g, a0.data()); Matrix J0 = DQ(*rhs,0.0,y0);
    Vector yq = y0 + noise; Matrix Jq = DQ(*rhs, 0.0, yq);
    printf("evaluated at y0 + d (d ~ %g): |g (J(y+d) - J(y))| = %.3g\n", pert, (g*(Jq-J0)).lpNorm<Eigen::Infinity>());
    printf("perturbed a by %g: |g (J(a+d) - J(a))| = %.3g\n", pert, (g*(J1-J0)).lpNorm<Eigen::Infinity>()); }
  Vector a2 = y0 - 1.2*g*f0; rhs->SetCorrector(1.2*g, a2.data()); Matrix J2 = DQ(*rhs,0.0,y0);
  Matrix D = 1.2*g*(J2 - J1);
  printf("|1.2g (J(1.2g) - J(g))| = %.3g\n", D.lpNorm<Eigen::Infinity>());
  Eigen::IOFormat fmt(2);
  if (argc > 6) { std::cout << "gamma(Jc-Ju):\n" << (g*(J1-Ju)).format(fmt) << "\n"; }
}
