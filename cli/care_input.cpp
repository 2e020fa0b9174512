#include "cli/care_input.h"

#include <set>
#include <string>
#include <vector>

#include "runtime/common/error.h"

namespace bipedlqr::cli {
namespace {

// The top-level keys of the input, in the order the messages list them.
const char* const kAcceptedKeys[] = {"A", "B", "Q", "R", "N"};

std::string accepted_keys() {
  std::string list;
  for (const char* k : kAcceptedKeys) list += std::string(list.empty() ? "" : ", ") + k;
  return list;
}

// nlohmann's message without its "[json.exception.…] " prefix.
std::string json_reason(const std::exception& e) {
  const std::string what = e.what();
  const size_t end = what.find("] ");
  return end == std::string::npos ? what : what.substr(end + 2);
}

// Parses the input. nlohmann::json keeps the last of duplicate keys silently and reports a number
// beyond double's range without its place, so a parser callback refuses duplicates (in any object)
// and remembers the top-level key being read, which the overflow message then names.
json parse_input(const std::string& text, const std::string& where) {
  std::vector<std::set<std::string>> open_objects;
  std::string top_key;
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      open_objects.emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      open_objects.pop_back();
    } else if (event == json::parse_event_t::key) {
      const std::string key = parsed.get<std::string>();
      if (depth == 1) top_key = key;
      if (!open_objects.back().insert(key).second) {
        throw InvalidArgument(where + ": duplicate key '" + key + "'" +
                              (depth > 1 ? " inside '" + top_key + "'" : std::string()));
      }
    }
    return true;
  };
  try {
    return json::parse(text, check);
  } catch (const json::parse_error& e) {
    throw InvalidArgument(where + ": not JSON: " + json_reason(e));
  } catch (const json::out_of_range& e) {  // 406: a number beyond the range of double
    throw InvalidArgument(where + (top_key.empty() ? std::string() : ": '" + top_key + "'") + ": " + json_reason(e) +
                          " (beyond the range of double)");
  }
}

void check_keys(const json& j, const std::string& where, const std::string& command) {
  if (!j.is_object()) {
    throw InvalidArgument(where + ": expected a JSON object with the keys " + accepted_keys() + " (N optional)");
  }
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    // A descriptor system (E ẋ = Ax + Bu, E x_{k+1} = Ax_k + Bu_k) needs E in every step of the solver (pencil,
    // residual, refinement); ignoring E would return the solution of another equation.
    if (key == "E") {
      throw InvalidArgument(where + ": 'E' (a descriptor system) is not supported: " + command +
                            " solves the standard equation (E = I); for a well-conditioned E pass E^-1 A and "
                            "E^-1 B (the gain K is the same, P = E^-T X E^-1)");
    }
    bool known = false;
    for (const char* k : kAcceptedKeys) known = known || key == k;
    if (!known) throw InvalidArgument(where + ": unknown key '" + key + "' (accepted: " + accepted_keys() + ")");
  }
}

}  // namespace

Eigen::MatrixXd matrix_from_json(const json& j, const std::string& key) {
  if (!j.contains(key)) throw InvalidArgument("missing key '" + key + "'");
  const json& m = j.at(key);
  if (!m.is_array() || m.empty()) throw InvalidArgument("'" + key + "' must be a non-empty list of rows");
  // A row that is not a list ("R": [1]) is a matrix given as a vector; an empty row ("A": [[]]) a
  // matrix without columns, which no solver takes.
  for (size_t i = 0; i < m.size(); ++i) {
    if (!m[i].is_array()) {
      throw InvalidArgument("'" + key + "' must be a list of rows (lists of numbers): row " + std::to_string(i) +
                            " is not a list" + (m[i].is_number() ? " (write [[1]] for a 1x1 matrix)" : ""));
    }
  }
  const size_t cols = m.at(0).size();
  if (cols == 0) throw InvalidArgument("'" + key + "' is empty: row 0 has no numbers");
  Eigen::MatrixXd M(m.size(), cols);
  for (size_t i = 0; i < m.size(); ++i) {
    if (m[i].size() != cols)
      throw InvalidArgument("'" + key + "' row " + std::to_string(i) + " has " + std::to_string(m[i].size()) +
                            (m[i].size() == 1 ? " number" : " numbers") + ", row 0 has " + std::to_string(cols));
    for (size_t k = 0; k < cols; ++k) {
      if (!m[i][k].is_number())
        throw InvalidArgument("'" + key + "'[" + std::to_string(i) + "][" + std::to_string(k) + "] is not a number");
      M(i, k) = m[i][k].get<double>();
    }
  }
  return M;
}

CareInput parse_care_input(const std::string& text, const std::string& where, const std::string& command) {
  const json j = parse_input(text, where);
  check_keys(j, where, command);
  CareInput in;
  in.has_n = j.contains("N");
  try {
    in.A = matrix_from_json(j, "A"), in.B = matrix_from_json(j, "B"), in.Q = matrix_from_json(j, "Q"),
    in.R = matrix_from_json(j, "R");
    if (in.has_n) in.N = matrix_from_json(j, "N");
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(where + ": " + e.what());
  }
  return in;
}

}  // namespace bipedlqr::cli
