// Defaults and checks shared by all mechanical models.
#include "dlm/mechanical_system.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

void MechanicalSystem::ConstraintTimeTerm(double, ConstVectorRef, VectorRef d) const {
  d.setZero();
}

namespace {

void CheckVector(ConstVectorRef v, int expected, const char* name, const char* what) {
  if (v.size() != expected) {
    std::ostringstream os;
    os << what << ": " << name << " has " << v.size() << " components, the model expects "
       << expected;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream os;
      os << what << ": " << name << "[" << i << "] is " << v[i] << "; every component must be "
         << "finite";
      throw Error(ReturnCode::kIllInput, os.str());
    }
  }
}

}  // namespace

void CheckState(const MechanicalSystem& system, ConstVectorRef x, ConstVectorRef y,
                const char* what) {
  CheckVector(x, system.nq(), "x", what);
  CheckVector(y, system.nq(), "y", what);
}

}  // namespace dlm
