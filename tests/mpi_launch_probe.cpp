// Built without MPI and started by mpiexec (tests/oil_sand_cyclic.cmake): the check that
// oil_sand_cyclic makes when it is built without MPI (examples/oil_sand_cyclic/launch.hpp),
// against the environment a real launcher sets.
#include <iostream>

#include "../examples/oil_sand_cyclic/launch.hpp"

int main() {
    if (const auto refusal = flagship::refuse_without_mpi("mpi_launch_probe")) {
        std::cerr << *refusal << "\n";
        return 1;
    }
    std::cout << "mpi_launch_probe: not started as one of several ranks\n";
    return 0;
}
