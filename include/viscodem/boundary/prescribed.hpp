#pragma once
// The default boundary control (what a boundary control is: boundary/boundary_policy.hpp).
#include <vector>

#include "viscodem/boundary/boundary_policy.hpp"
#include "viscodem/core/wall.hpp"

namespace viscodem {

/// Every wall keeps the velocity it was given (zero: fixed).
struct PrescribedWalls {
    static constexpr const char* name = "prescribed walls";
    void operator()(std::vector<Wall>&, const StepInfo&) const {}
};
static_assert(BoundaryPolicy<PrescribedWalls>);

} // namespace viscodem
