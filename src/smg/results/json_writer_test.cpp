#include "smg/results/json_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "smg/util/random.hpp"

namespace smg {
namespace {

// A random document, described on a sink: nested objects and arrays (some empty), strings
// that need escaping, integers, doubles of every magnitude and the non-finite ones (null),
// and small parts given whole as Json values.
template <class Sink>
void random_document(Sink& out, Rng& rng, int depth) {
  auto scalar = [&](Sink& sink) {
    switch (rng.uniform_int(0, 8)) {
      case 0:
        sink.value(static_cast<std::int64_t>(rng.uniform_int(-1000000, 1000000)));
        break;
      case 1:
        sink.value(std::uint64_t{18446744073709551615u} - static_cast<std::uint64_t>(rng.uniform_int(0, 9)));
        break;
      case 2:
        sink.value(std::pow(10.0, -320 + 628 * rng.uniform01()) * (rng.uniform01() < 0.5 ? -1 : 1));
        break;
      case 3:
        sink.value(static_cast<double>(rng.uniform_int(-5, 5)) * (rng.uniform01() < 0.5 ? 1 : 0.125));
        break;
      case 4: {
        const double special[] = {0.0,
                                  -0.0,
                                  std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::quiet_NaN(),
                                  1e-5,
                                  1e15,
                                  1e16,
                                  1e21,
                                  0.1,
                                  1.0 / 3};
        sink.value(special[rng.uniform_int(0, 9)]);
        break;
      }
      case 5:
        sink.value(rng.uniform01() < 0.5);
        break;
      case 6:
        sink.value(std::string("tab\t quote\" back\\ newline\n ctrl\x01 é ω"));
        break;
      case 7:
        sink.value(Json{{"a", 1}, {"b", Json::array({1.5, "x", Json::object(), Json::array()})}, {"c", nullptr}});
        break;
      default:
        sink.value(Json::array());
    }
  };
  const bool object = rng.uniform01() < 0.5;
  object ? out.begin_object() : out.begin_array();
  const auto n = rng.uniform_int(0, 4);
  for (std::int64_t k = 0; k < n; ++k) {
    if (object) out.key(k == 0 ? std::string("key \"with\" escapes\n") : "k" + std::to_string(k));
    if (depth < 4 && rng.uniform01() < 0.4)
      random_document(out, rng, depth + 1);
    else
      scalar(out);
  }
  object ? out.end_object() : out.end_array();
}

TEST(JsonWriter, WritesTheBytesOfNlohmannsDumpOfTheSameDocument) {
  for (int indent : {0, 1, 2, 4}) {
    Rng rng(static_cast<std::uint64_t>(100 + indent)), same(static_cast<std::uint64_t>(100 + indent));
    for (int trial = 0; trial < 300; ++trial) {
      JsonBuilder built;
      random_document(built, rng, 0);
      std::ostringstream streamed;
      JsonWriter writer(streamed, indent);
      random_document(writer, same, 0);
      ASSERT_EQ(streamed.str(), built.result().dump(indent)) << "indent " << indent << ", trial " << trial;
    }
  }
}

TEST(JsonWriter, WritesDoublesAsNlohmannDoes) {
  Rng rng(9);
  for (int k = 0; k < 100000; ++k) {
    // Random bit patterns: every exponent and mantissa, subnormals included.
    const auto bits = static_cast<std::uint64_t>(rng.uniform_int(0, -1));
    double x;
    std::memcpy(&x, &bits, sizeof x);
    std::ostringstream out;
    JsonWriter(out, 2).value(x);
    ASSERT_EQ(out.str(), Json(x).dump()) << "bits " << bits;
  }
}

}  // namespace
}  // namespace smg
