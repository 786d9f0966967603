#pragma once
// Everything of ViscoDEM that needs only the core dependencies (Eigen, Boost headers, zlib,
// OpenMP where present): one include for a first program or an experiment. It costs compile time
// (every header, Eigen's solvers included); projects that care include the headers they use.
// Not here, because they need the io component (find_package(viscodem COMPONENTS io), target
// viscodem::io: toml++, stb and nlohmann-json): io/config.hpp, io/png.hpp, io/json.hpp,
// io/micrograph.hpp, and the oil-sand study (oilsand/), which is an application of the library
// rather than a part of it. The order below is the layer order (docs/architecture.md, "Layers").

#include "viscodem/core/assembly.hpp"
#include "viscodem/core/box.hpp"
#include "viscodem/core/domain.hpp"
#include "viscodem/core/error.hpp"
#include "viscodem/core/phase.hpp"
#include "viscodem/core/policy_name.hpp"
#include "viscodem/core/raster.hpp"
#include "viscodem/core/vec2.hpp"
#include "viscodem/core/wall.hpp"

#include "viscodem/detect/broad_phase.hpp"

#include "viscodem/contact/burgers.hpp"
#include "viscodem/contact/burgers_closed_form.hpp"
#include "viscodem/contact/by_phase.hpp"
#include "viscodem/contact/capillary.hpp"
#include "viscodem/contact/capillary_formulas.hpp"
#include "viscodem/contact/concepts.hpp"
#include "viscodem/contact/contact_view.hpp"
#include "viscodem/contact/excluded_volume.hpp"
#include "viscodem/contact/linear.hpp"
#include "viscodem/contact/squeeze_film.hpp"
#include "viscodem/contact/sum.hpp"

#include "viscodem/integrate/body_motion.hpp"
#include "viscodem/integrate/damping.hpp"
#include "viscodem/integrate/damping_policy.hpp"
#include "viscodem/integrate/integrator_policy.hpp"
#include "viscodem/integrate/leapfrog.hpp"
#include "viscodem/integrate/odeint.hpp"
#include "viscodem/integrate/velocity_verlet.hpp"

#include "viscodem/boundary/boundary_policy.hpp"
#include "viscodem/boundary/platen.hpp"
#include "viscodem/boundary/prescribed.hpp"
#include "viscodem/boundary/servo.hpp"

#include "viscodem/simulation.hpp"
#include "viscodem/simulation/capillary_bridges.hpp"
#include "viscodem/simulation/run_guard.hpp"
#include "viscodem/simulation_policies.hpp"

#include "viscodem/measure/dynamic.hpp"
#include "viscodem/measure/network_stiffness.hpp"
#include "viscodem/measure/phase_area.hpp"
#include "viscodem/measure/porosity.hpp"
#include "viscodem/measure/stress.hpp"

#include "viscodem/sample/clump.hpp"
#include "viscodem/sample/grain_shapes.hpp"
#include "viscodem/sample/image.hpp"
#include "viscodem/sample/pack.hpp"
#include "viscodem/sample/psd.hpp"
#include "viscodem/sample/water_films.hpp"

#include "viscodem/calibrate/burgers_fit.hpp"
#include "viscodem/calibrate/dsr_data.hpp"
#include "viscodem/calibrate/micro_macro.hpp"
#include "viscodem/calibrate/tts.hpp"

#include "viscodem/io/box_history.hpp"
#include "viscodem/io/csv.hpp"
#include "viscodem/io/dsr_csv.hpp"
#include "viscodem/io/history.hpp"
#include "viscodem/io/progress.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/io/sieve_csv.hpp"
#include "viscodem/io/vtk.hpp"
