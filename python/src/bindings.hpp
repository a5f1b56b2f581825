#pragma once
// What the parts of the Python module `smg._smg` share: the result holders (each keeps the
// scenario it was computed on, so that save() writes the CLI's files), numpy views that keep
// their owner alive, and the calls that bind each part.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "settings.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/price.hpp"
#include "smg/app/solve.hpp"
#include "smg/leader/indicators.hpp"
#include "smg/model/scenario.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/information_relaxation.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/storage_game.hpp"

namespace smg::python {

namespace py = pybind11;

/// An equilibrium of G2 (from solve, or the best point of price, or a report job).
struct Solution {
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const DemandGameSolution> data;  ///< may point into a larger result it keeps alive
  DemandGameOptions options;                       ///< the lower level's, for the files' metadata
};

struct Pricing {
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const app::PriceResult> data;
};

/// A mixed policy of the storage game G1 with the game it belongs to.
struct StoragePolicy {
  std::shared_ptr<const Scenario> scenario;  ///< the scenario the game was built from (null: unknown)
  std::shared_ptr<const StorageGame> game;
  std::shared_ptr<const Policy> data;
};

/// A policy evaluated, with its NashConv when computed.
struct Evaluation {
  std::shared_ptr<const void> owner;  ///< keeps `data`, `game` and `nashconv` alive
  std::shared_ptr<const Scenario> scenario;  ///< the scenario `game` was built from (pickle builds it again)
  const ProfileEvaluation* data = nullptr;
  const StorageGame* game = nullptr;  ///< its classes of identical users
  const NashConvResult* nashconv = nullptr;
  const RelaxationBound* bound = nullptr;  ///< the NashConv bound by information relaxation, if asked for
};

struct Learning {
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const app::LearnResult> data;
};

/// A read-only numpy array over `data` (no copy) whose base is `owner`, so that the array
/// keeps the memory alive after the Python result object is dropped. C order unless
/// `strides` (bytes) are given.
template <class T>
py::array_t<T> view(py::handle owner, const T* data, std::vector<py::ssize_t> shape,
                    std::vector<py::ssize_t> strides = {}) {
  if (strides.empty()) {
    strides.assign(shape.size(), static_cast<py::ssize_t>(sizeof(T)));
    for (std::size_t k = shape.size(); k-- > 1;) strides[k - 1] = strides[k] * shape[k];
  }
  static const T empty{};
  py::array_t<T> a(shape, strides, data ? data : &empty, owner);  // a null pointer would make numpy allocate
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <class T>
py::array_t<T> view(py::handle owner, const std::vector<T>& v) {
  return view(owner, v.data(), {static_cast<py::ssize_t>(v.size())});
}

/// Wraps a Solution as the Python class smg.Solution.
py::object make_solution(std::shared_ptr<const Scenario> scenario, std::shared_ptr<const DemandGameSolution> data,
                         const DemandGameOptions& options);
/// Wraps a ProfileEvaluation (and NashConv, and its bound) that `owner` keeps alive as smg.Evaluation;
/// `scenario` is the one `game` was built from (StorageGame(*scenario)).
py::object make_evaluation(std::shared_ptr<const void> owner, std::shared_ptr<const Scenario> scenario,
                           const ProfileEvaluation& data, const StorageGame& game,
                           const NashConvResult* nashconv = nullptr, const RelaxationBound* bound = nullptr);

/// A packed result (app/result_packets.hpp) as Python bytes, and back.
inline py::bytes packet_bytes(const std::vector<std::byte>& packet) {
  return py::bytes(reinterpret_cast<const char*>(packet.data()), packet.size());
}
inline std::vector<std::byte> packet_of(const py::handle& bytes) {
  const std::string text = bytes.cast<py::bytes>();
  const auto* first = reinterpret_cast<const std::byte*>(text.data());
  return {first, first + text.size()};
}

/// The lower level's keywords (solver, seed, tolerance, max_iterations) of a settings struct
/// with a `lower` (app::LowerLevelSettings): smg.solve's and smg.price's.
template <class S>
SettingsFields<S> lower_level_fields() {
  SettingsFields<app::LowerLevelSettings> lower;
  lower.options(app::lower_level_options());
  SettingsFields<S> f;
  f.nest(
      lower, [](auto& s) -> auto& { return s.lower; });
  return f;
}

/// smg.learn's keywords (app::LearnSettings); smg.price nests them (its `learn`).
const SettingsFields<app::LearnSettings>& learn_fields();

/// The demand-response indicators (indicators_binding.cpp): indicators.json's entry of one
/// tariff as a dict, plus its load curves as arrays.
py::dict indicators_dict(const std::string& tariff, const std::string& label, const DemandResponseIndicators& r);
/// The same of a whole entry (with its `optimum`, if any).
py::dict indicators_dict(const app::TariffIndicators& t);
py::dict solution_indicators(const Solution& s, const std::string& tariff, std::optional<std::string> label);
py::dict evaluation_indicators(const Evaluation& e, const std::string& tariff, const std::string& label);
/// The flat-tariff baseline of a G2 equilibrium: the flat price (given, the scenario's
/// [baseline] flat_price, else revenue-neutral), its indicators, the users' demands and values.
py::dict flat_baseline(const Solution& s, std::optional<double> price);

/// A price rule as a dict: {alpha, beta, gamma1, gamma2} for the study rule, else "rule" and the
/// family's keys as in a scenario file's [pricing] (demand_game_binding.cpp).
py::dict pricing_rule_dict(const PricingRule& p);

void bind_errors(py::module_& m);
void bind_progress(py::module_& m);
void bind_scenario(py::module_& m);
void bind_demand_game(py::module_& m);
void bind_price(py::module_& m);
void bind_storage_game(py::module_& m);
void bind_chain(py::module_& m);
void bind_report(py::module_& m);

}  // namespace smg::python
