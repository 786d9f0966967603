#pragma once
// The NamedPolicy concept: a policy that says what it is. The run log prints an integrator's name;
// a sample file tags each policy's state with it (io/sample_file.hpp), so that a run resumed with
// another policy is refused by name instead of reading the wrong fields.
#include <concepts>
#include <string_view>

namespace viscodem {

/// `static constexpr const char* name = "leapfrog";`
template <class P>
concept NamedPolicy = requires {
    { P::name } -> std::convertible_to<std::string_view>;
};

} // namespace viscodem
