#pragma once
// Whether this process was started by an MPI launcher (mpirun, mpiexec, srun with PMI) as one
// of several. A build without MPI must not run then: each process would run the whole study
// into the same folder, writing the same files at once.
#include <cstdlib>
#include <optional>
#include <string>

namespace flagship {

/// The environment variable that shows it ("OMPI_COMM_WORLD_SIZE=2"), if any: a world size
/// above 1, or a rank above 0, as Open MPI, MPICH and Intel MPI (PMI), PMIx launchers and
/// MVAPICH set them.
inline std::optional<std::string> started_as_mpi_rank() {
    const auto above = [](const char* name, long limit) -> std::optional<std::string> {
        const char* v = std::getenv(name);
        if (!v || !*v) return std::nullopt;
        char* end = nullptr;
        const long n = std::strtol(v, &end, 10);
        if (*end != '\0' || n <= limit) return std::nullopt;
        return std::string(name) + "=" + v;
    };
    for (const char* size :
         {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "MV2_COMM_WORLD_SIZE", "MPI_LOCALNRANKS"})
        if (auto s = above(size, 1)) return s;
    for (const char* rank :
         {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "MV2_COMM_WORLD_RANK"})
        if (auto s = above(rank, 0)) return s;
    return std::nullopt;
}

/// The refusal of a program built without MPI, or none where it was not started as one of
/// several ranks.
inline std::optional<std::string> refuse_without_mpi(const std::string& program) {
    const auto sign = started_as_mpi_rank();
    if (!sign) return std::nullopt;
    return program + ": started by an MPI launcher as one of several processes (" + *sign +
           "), but built without MPI: every process would run the whole study into the same "
           "folder. Build it with MPI (scripts/setup.sh installs libopenmpi-dev; CMake finds it "
           "unless -DVISCODEM_MPI=OFF), or run it without mpirun.";
}

} // namespace flagship
