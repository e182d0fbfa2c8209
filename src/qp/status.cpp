#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp {

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::Solved:
      return "Solved";
    case Status::MaxIterations:
      return "MaxIterations";
    case Status::Infeasible:
      return "Infeasible";
    case Status::NumericalFailure:
      return "NumericalFailure";
    case Status::InvalidInput:
      return "InvalidInput";
  }
  return "Unknown";
}

const char* toString(SolverKind s) noexcept {
  switch (s) {
    case SolverKind::InteriorPoint:
      return "InteriorPoint";
    case SolverKind::ActiveSet:
      return "ActiveSet";
    case SolverKind::Auto:
      return "Auto";
  }
  return "Unknown";
}

}  // namespace ommpc::qp
