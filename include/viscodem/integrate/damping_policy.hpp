#pragma once
// The DampingPolicy concept: what Simulation asks of a body-damping policy.
//
// A damping policy is a move-constructible type with
//   double apply(Assembly& a, double dt)  changes body_force and body_torque after each contact
//                                         pass (kinematic bodies left alone) and returns the
//                                         energy it removes over dt [J], booked in the ledger.
// Optional hooks:
//   ValidatedDamping  void validate() const: throws input_error naming a bad parameter and its
//                     value; the Simulation constructor calls it.
//   NamedPolicy       static constexpr const char* name: tags its state in sample files
//                     (core/policy_name.hpp).
//   Serializable      template <class Archive> void serialize(Archive&) (contact/concepts.hpp).
#include <concepts>

#include "viscodem/core/assembly.hpp"

namespace viscodem {

namespace detail {
template <class D>
concept damping_applies = requires(D& damping, Assembly& a, double dt) {
    { damping.apply(a, dt) } -> std::convertible_to<double>;
};
} // namespace detail

template <class D>
concept DampingPolicy = detail::damping_applies<D> && std::move_constructible<D>;

template <class D>
concept ValidatedDamping = DampingPolicy<D> && requires(const D& d) {
    d.validate();
};

/// Reads better than a template error from inside Simulation::compute_forces.
template <class D>
constexpr bool check_damping() {
    static_assert(detail::damping_applies<D>,
                  "a damping policy needs double apply(Assembly& a, double dt): it changes the "
                  "bodies' force and torque and returns the energy it removed [J] "
                  "(integrate/damping_policy.hpp)");
    static_assert(std::move_constructible<D>,
                  "a damping policy must be move-constructible: the Simulation keeps it by value");
    return DampingPolicy<D>;
}

} // namespace viscodem
