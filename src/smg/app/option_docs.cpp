// options_markdown(): docs/options.md's tables, from the jobs' options tables.
#include <fmt/format.h>

#include "smg/app/evaluate.hpp"
#include "smg/app/field_names.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/option_table.hpp"
#include "smg/app/price.hpp"
#include "smg/app/report.hpp"
#include "smg/app/solve.hpp"

namespace smg::app {
namespace {

/// `|` would end a cell.
std::string cell(std::string text) {
  for (std::size_t p = 0; (p = text.find('|', p)) != std::string::npos; p += 2) text.replace(p, 1, "\\|");
  return text;
}

template <class S>
std::string table_markdown(const std::string& command, const OptionTable<S>& table) {
  std::string out = fmt::format(
      "### smg {}\n\n| flag | keyword | what it does | allowed | default |\n|---|---|---|---|---|\n", command);
  for (const OptionRecord<S>& r : table.records()) {
    const std::string what = OptionTable<S>::what_text(r, true);
    out += fmt::format("| `{}` | `{}` | {} | {} | {} |\n", field_name(r.name, FieldStyle::Flag),
                       field_name(r.name, FieldStyle::Keyword), cell(what), cell(OptionTable<S>::allowed_text(r)),
                       cell(OptionTable<S>::default_text(r)));
  }
  return out + "\n";
}

}  // namespace

std::string options_markdown() {
  return table_markdown("solve", lower_level_options()) + table_markdown("learn", learn_options()) +
         table_markdown("price", price_options()) + table_markdown("evaluate", evaluate_options()) +
         table_markdown("report", report_options());
}

}  // namespace smg::app
