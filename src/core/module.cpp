// vicontrol's compiled core: the whole simulation loop of vicontrol/simulation/simulator.py in
// C++ on Pinocchio, bound with nanobind. Python builds and validates the scenario and hands
// plain parameters (vicontrol/simulation/compiled_params.py); the core returns the record arrays
// and what the safety checks found, and Python writes the messages with its own code. The loop
// is loop.hpp (its parts), parse.cpp (reading the parameters) and loop.cpp (running it).
#include "loop.hpp"

NB_MODULE(_vicontrol_core, mod) {
  namespace nb = nanobind;
  mod.attr("pinocchio_version") = PINOCCHIO_VERSION;
  mod.def("run", [](nb::dict params, nb::object progress, long max_steps, nb::object stop_check) {
    vc::Loop loop;
    loop.parse(params);
    return loop.run(progress, max_steps, stop_check);
  }, nb::arg("params"), nb::arg("progress") = nb::none(), nb::arg("max_steps") = -1,
     nb::arg("stop_check") = nb::none(),
     "Run the loop on plain parameters; returns the record and the safety findings.");
  mod.def("floor_seconds", [](nb::dict params, long steps) {
    vc::Loop loop;
    loop.parse(params);
    return loop.floor_seconds(steps);
  }, nb::arg("params"), nb::arg("steps"),
     "Seconds of the bare Pinocchio calls of `steps` controller steps.");
}
