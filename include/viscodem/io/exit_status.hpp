#pragma once
// How a program ends when something throws: one line on stderr naming the program and what went
// wrong, and an exit status a script can act on. Used in the catch of a function-try-block on
// main, where every local writer has been closed, so what the program wrote is on disk:
//
//   int main(int argc, char** argv) try {
//       ...
//   } catch (...) {
//       return viscodem::failure_exit("cookbook_pour");
//   }
#include <exception>
#include <iostream>
#include <string_view>

#include "viscodem/core/error.hpp"

namespace viscodem {

/// Exit status of a run stopped by a check (instability_error, run_stopped_error).
inline constexpr int exit_run_stopped = 2;
/// Exit status of anything else: bad input, a computation that failed, an I/O error.
inline constexpr int exit_failure = 1;

/// Call inside a catch block: prints "program: message" (for a stopped run with the note that
/// the files written so far are kept) and returns the exit status for the exception in flight.
inline int failure_exit(std::string_view program) noexcept {
    try {
        throw;
    } catch (const instability_error& e) {
        std::cerr << program << ": " << e.what() << "\n"
                  << program << ": the run stopped; the files written so far are kept\n";
        return exit_run_stopped;
    } catch (const std::exception& e) {
        std::cerr << program << ": " << e.what() << "\n";
    } catch (...) {
        std::cerr << program << ": stopped by an exception that is not a std::exception\n";
    }
    return exit_failure;
}

} // namespace viscodem
