// SPDX-License-Identifier: BSD-3-Clause
// Writes the C ABI's params structs, its input struct and each controller's functions from the
// registry's rows (include/ehs/config/controller_rows.hpp, Row::c_abi: which struct, which
// symbols) and the descriptions (src/rt/c_abi/c_abi_fields.hpp):
//   include/ehs/rt/ehs_rt_params.h  the C declarations, each field with its unit, rule, default
//                                   and meaning as a comment, and the params structs'
//                                   EHS_RT_*_MIN_SIZE sizes (the input's is in ehs_rt.h);
//   src/rt/c_abi/c_abi_table.inc    the mapping table: the C field of every described field, in
//                                   the order of the walk (src/rt/c_api.cpp);
//   src/rt/c_abi/c_abi_functions.inc  each controller's ehs_rt_default_*, ehs_rt_create*,
//                                   ehs_rt_update_* (declared in ehs_rt_params.h);
//   src/config/c_abi_config.inc     the configuration library's C struct of each Params;
//   tools/c_abi_layout.txt          the committed layout: which ABI version added each field.
// The layout keeps the ABI (ehs_rt.h, versioning rules 2-3): the fields already in it keep their
// place, type and name; a described field that is not in it yet is appended at the end of its
// struct, under the ABI minor version after both the layout's newest and ehs_rt.h's
// EHS_RT_ABI_VERSION (then raise EHS_RT_ABI_VERSION to it: ehs_rt.h refuses to compile below); a field
// that is in it but no longer described is refused (fields are never removed).
//
//   ehs_gen_c_abi --write SOURCE_DIR   regenerate the five files
//   ehs_gen_c_abi --check SOURCE_DIR   exit 1 naming every file that is stale (ctest c_abi_generated)
// Built from the rt headers and the registry's header alone (tools/CMakeLists.txt).
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "c_abi_fields.hpp"
#include "ehs/config/controller_rows.hpp"  // the registry rows: which structs, their symbols

namespace {

using namespace ehs;
using namespace ehs::rt::c_abi;

struct Field {
  std::string c_name, c_type, unit, doc, rule, default_value;
  std::uint32_t version = 0;
};

std::string hex(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", static_cast<unsigned>(v));
  return b;
}

std::string version_text(std::uint32_t v) {
  return std::to_string(v >> 16) + "." + std::to_string(v & 0xffffu);
}

/// Every described field of one C struct, in the order of the walk.
class Collector {
 public:
  std::vector<Field> fields;
  void number(double& x, const param::Info& i, const param::Range& r) { add(i, "double", r.text(), param::format_number(x)); }
  template <class Int>
  void integer(Int& x, const param::Info& i, const param::Range& r) {
    add(i, "int", r.text(true), std::to_string(static_cast<long long>(x)));
  }
  void flag(bool& b, const param::Info& i) { add(i, "int", "0 or 1", b ? "1" : "0"); }
  template <class E>
  void choice(E& e, const param::Info& i, const param::Choices<E>& c) {
    std::string rule = "one of: ";
    bool first = true;
    for (const auto& [name, value] : c.items) {
      rule += (first ? "" : ", ") + std::to_string(static_cast<int>(value)) + " = " + name;
      first = false;
    }
    add(i, "int", rule, std::to_string(static_cast<int>(e)));
  }

 private:
  void add(const param::Info& i, const char* type, std::string rule, std::string def) {
    fields.push_back({std::string(i.name), type, std::string(i.unit), std::string(i.doc), std::move(rule), std::move(def)});
  }
};

struct CStruct {
  std::string name, what;
  std::vector<Field> walk;  ///< described fields, walk order
  bool min_size = true;     ///< emit EHS_RT_*_MIN_SIZE (the first version's size)
  // A controller's params struct (a registry row's CAbi): its functions.
  bool controller = false, default_function = true;
  std::string rows, symbol, header, params_type, controller_type;
  [[nodiscard]] std::string fn(const char* verb) const {  // ehs_rt_create_pid, ehs_rt_update_pid_params, ...
    const std::string v = verb;
    if (v == "create") return symbol.empty() ? "ehs_rt_create" : "ehs_rt_create_" + symbol;
    return "ehs_rt_" + v + "_" + (symbol.empty() ? "" : symbol + "_") + "params";
  }
};

/// The C++ spelling of T (GCC's and Clang's __PRETTY_FUNCTION__: "... [with T = ehs::rt::X; ...]"
/// or "... [T = ehs::rt::X]").
template <class T>
std::string type_name() {
  const std::string f = __PRETTY_FUNCTION__;
  const auto at = f.find("T = ") + 4;
  return "::" + f.substr(at, f.find_first_of(";]", at) - at);
}

template <class Params>
CStruct collect(std::string_view name, std::string_view what, Params p, bool min_size = true) {
  Collector c;
  describe_c(p, c);
  CStruct s;
  s.name = name;
  s.what = what;
  s.walk = std::move(c.fields);
  s.min_size = min_size;
  return s;
}

/// The params struct of every registry row that names one (Row::c_abi), once, in registry order.
template <class... R>
void collect_rows(std::vector<CStruct>& out, config::rows::List<R...>) {
  (
      [&] {
        if constexpr (config::rows::kHasCStruct<R>) {
          const config::rows::CAbi& a = R::c_abi;
          for (auto& s : out) {
            if (s.name == a.c_struct) {
              s.rows += ", " + std::string(R::name);
              return;
            }
          }
          CStruct s = collect(a.c_struct, a.what, typename R::Params{});
          s.controller = true;
          s.default_function = a.default_function;
          s.rows = R::name;
          s.symbol = a.symbol;
          s.header = a.header;
          s.params_type = type_name<typename R::Params>();
          s.controller_type = type_name<typename R::Controller>();
          out.push_back(std::move(s));
        }
      }(),
      ...);
}

std::vector<CStruct> described_structs() {
  std::vector<CStruct> out;
  collect_rows(out, config::rows::Registry{});
  // Its minimum size is not its first version's: ehs_rt.h defines EHS_RT_INPUT_MIN_SIZE.
  out.push_back(collect("ehs_rt_input",
                        "one sample's input (ehs::rt::AxisInput; ehs_rt_default_input: nothing given, enabled). setpoint_m "
                        "NaN: the built-in reference; finite: a streamed setpoint whose missing derivatives come from the fit or "
                        "the shaper (reference_shaper_bandwidth_rad_s)",
                        rt::AxisInput{}, false));
  return out;
}

struct LayoutEntry {
  std::uint32_t version;
  std::string type, name;
};
using Layout = std::map<std::string, std::vector<LayoutEntry>>;

Layout read_layout(const std::string& path) {
  Layout l;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    std::string s, v, t, n;
    is >> s >> v >> t >> n;
    l[s].push_back({static_cast<std::uint32_t>(std::stoul(v, nullptr, 16)), t, n});
  }
  return l;
}

/// The C layout of each struct: the committed fields in their order, then the new ones.
/// Returns an error text if a committed field is gone or changed type.
std::string resolve(std::vector<CStruct>& structs, const Layout& layout, std::vector<std::vector<Field>>& out,
                    std::uint32_t& newest, std::uint32_t abi_version) {
  newest = std::max(0x00010000u, abi_version);  // a new field comes after the ABI as it is now
  for (const auto& [s, entries] : layout) {
    for (const auto& e : entries) newest = std::max(newest, e.version);
  }
  bool appended = false;
  const std::uint32_t next = newest + 1;
  newest = 0x00010000u;
  for (const auto& [s, entries] : layout) {
    for (const auto& e : entries) newest = std::max(newest, e.version);
  }
  for (auto& st : structs) {
    std::vector<Field> fields;
    std::set<std::string> placed;
    const auto it = layout.find(st.name);
    if (it != layout.end()) {
      for (const auto& e : it->second) {
        const Field* f = nullptr;
        for (const auto& w : st.walk) {
          if (w.c_name == e.name) f = &w;
        }
        if (f == nullptr) {
          return std::string(st.name) + "." + e.name + " is in the layout but no longer described: fields are never removed (ehs_rt.h rule 2)";
        }
        if (f->c_type != e.type) {
          return std::string(st.name) + "." + e.name + " changed type from " + e.type + " to " + f->c_type + " (ehs_rt.h rule 2)";
        }
        fields.push_back(*f);
        fields.back().version = e.version;
        placed.insert(e.name);
      }
    }
    for (const auto& w : st.walk) {
      if (placed.count(w.c_name)) continue;
      fields.push_back(w);
      // A new field of a struct in the layout, or a new struct: the next version (1.0 only for the first layout).
      fields.back().version = layout.empty() ? 0x00010000u : next;
      appended = appended || !layout.empty();
    }
    out.push_back(std::move(fields));
  }
  if (appended) newest = next;
  return {};
}

std::string comment_safe(std::string s) {
  for (std::size_t p; (p = s.find("*/")) != std::string::npos;) s.replace(p, 2, "* /");
  return s;
}

std::string upper(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(ch >= 'a' && ch <= 'z' ? ch - 'a' + 'A' : ch);
  return s;
}

std::string min_size_macro(const std::string& name) { return upper(name) + "_MIN_SIZE"; }

/// The controllers' functions (ehs_rt.h says what each does), one group per params struct.
std::string functions(const std::vector<CStruct>& structs, const std::vector<std::vector<Field>>& layout) {
  std::string h =
      "\n/* ---- Each controller's functions: ehs_rt_default_*_params (the C++ defaults, struct_size = sizeof),\n"
      " * ehs_rt_create* and ehs_rt_update_*_params (ehs_rt.h: \"Create\" and \"Parameters at run time\"). */\n";
  for (std::size_t s = 0; s < structs.size(); ++s) {
    const CStruct& st = structs[s];
    if (!st.controller) continue;
    const std::uint32_t since = layout[s].empty() ? 0x00010000u : layout[s].front().version;
    h += "\n/* controller.type = " + st.rows + (since > 0x00010000u ? " (since " + version_text(since) + ")" : "") +
         " */\n";
    if (st.default_function) h += "void " + st.fn("default") + "(" + st.name + "* p);\n";
    h += "ehs_rt_status " + st.fn("create") + "(const " + st.name +
         "* p, ehs_rt_controller** out, char* err, size_t err_size);\n";
    h += "ehs_rt_status " + st.fn("update") + "(ehs_rt_controller* c, const " + st.name +
         "* p, char* err, size_t err_size);\n";
  }
  return h;
}

/// src/rt/c_abi/c_abi_functions.inc: the definitions of the functions above (src/rt/c_api.cpp).
std::string rt_functions(const std::vector<CStruct>& structs) {
  std::string t =
      "// SPDX-License-Identifier: BSD-3-Clause\n"
      "// GENERATED by tools/gen_c_abi.cpp from the registry's rows (include/ehs/config/controller_rows.hpp,\n"
      "// Row::c_abi): do not edit. The functions of each controller's params struct, over the templates\n"
      "// of src/rt/c_api.cpp, which includes this file after them.\n";
  for (const auto& st : structs) {
    if (st.controller) t += "#include \"" + st.header + "\"\n";
  }
  for (const auto& st : structs) {
    if (!st.controller) continue;
    const std::string min = min_size_macro(st.name), c = "const " + st.name + "* p";
    t += "\n// controller.type = " + st.rows + "\n";
    if (st.default_function) {
      t += "void " + st.fn("default") + "(" + st.name + "* out) {\n  if (out != nullptr) params_to_c(" +
           st.params_type + "{}, *out);\n}\n";
    }
    t += "ehs_rt_status " + st.fn("create") + "(" + c + ", ehs_rt_controller** out, char* err, std::size_t err_size) {\n" +
         "  return create<" + st.controller_type + ", " + st.params_type + ">(p, " + min + ", out, err, err_size);\n}\n";
    t += "ehs_rt_status " + st.fn("update") + "(ehs_rt_controller* c, " + c + ", char* err, std::size_t err_size) {\n" +
         "  return rt_update<" + st.params_type + ">(c, p, " + min + ", err, err_size, \"" +
         st.rows.substr(0, st.rows.find(',')) + " (" + st.fn("create") + ")\");\n}\n";
  }
  return t;
}

/// src/config/c_abi_config.inc: the configuration library's C struct of each Params (src/config/c_api.cpp).
std::string config_functions(const std::vector<CStruct>& structs) {
  std::string t =
      "// SPDX-License-Identifier: BSD-3-Clause\n"
      "// GENERATED by tools/gen_c_abi.cpp from the registry's rows (include/ehs/config/controller_rows.hpp,\n"
      "// Row::c_abi): do not edit. Each controller's C params struct and create function, for the\n"
      "// translation of a configuration (src/config/c_api.cpp includes this file).\n";
  for (const auto& st : structs) {
    if (!st.controller) continue;
    t += "\ntemplate <>\nstruct CStructOf<" + st.params_type + "> {\n  using type = " + st.name +
         ";\n  static constexpr const char* name = \"" + st.name + "\";\n  static constexpr const char* create_function = \"" +
         st.fn("create") + "\";\n  static ehs_rt_status create(const type* c, ehs_rt_controller** out, char* err, std::size_t n) {\n    return " +
         st.fn("create") + "(c, out, err, n);\n  }\n};\n";
  }
  return t;
}

std::string header(const std::vector<CStruct>& structs, const std::vector<std::vector<Field>>& layout,
                   std::uint32_t newest) {
  std::string h =
      "/* SPDX-License-Identifier: BSD-3-Clause */\n"
      "/* The params structs, the input struct and each controller's functions of the C ABI (ehs_rt.h,\n"
      " * which includes this file after ehs_rt_status and ehs_rt_controller).\n"
      " * GENERATED by tools/gen_c_abi.cpp from the registry's rows (controller_rows.hpp) and the field\n"
      " * descriptions (describe(), beside each C++ struct; src/rt/c_abi/c_abi_fields.hpp): do not edit; regenerate with `ehs_gen_c_abi --write .`.\n"
      " * Each field: [unit] meaning; rule; default (of ehs_rt_default_*). Fields are only appended. */\n"
      "#ifndef EHS_RT_PARAMS_H\n#define EHS_RT_PARAMS_H\n\n#include <stddef.h>\n\n"
      "/* The newest ABI version that added a field here (EHS_RT_ABI_VERSION is at least this). */\n"
      "#define EHS_RT_PARAMS_LAYOUT_VERSION " + hex(newest) + "u\n"
      "/* Declares a field of an X(type, name) list below. */\n#define EHS_RT_DECLARE_PARAM(type, name) type name;\n";
  for (std::size_t s = 0; s < structs.size(); ++s) {
    const std::string name = structs[s].name;
    h += "\n/* " + comment_safe(structs[s].what) + " */\ntypedef struct " + name + " {\n  size_t struct_size;\n";
    std::uint32_t v = 0;
    std::string first_later;  // the first field after the struct's first version
    const std::uint32_t first = layout[s].empty() ? 0x00010000u : layout[s].front().version;
    for (const auto& f : layout[s]) {
      if (f.version != v) {
        v = f.version;
        h += "  /* version " + version_text(v) + " */\n";
        if (v != first && first_later.empty()) first_later = f.c_name;
      }
      h += "  " + f.c_type + " " + f.c_name + "; /* [" + f.unit + "] " + comment_safe(f.doc) + "; " +
           comment_safe(f.rule) + "; default " + f.default_value + " */\n";
    }
    h += "} " + name + ";\n";
    // Each version's fields as an X(type, name) list, e.g. for a client that declares an older layout.
    for (std::uint32_t ver = 0x00010000u; ver <= newest; ++ver) {
      std::string list;
      for (const auto& f : layout[s]) {
        if (f.version == ver) list += " \\\n  X(" + f.c_type + ", " + f.c_name + ")";
      }
      if (list.empty()) continue;
      std::string v = version_text(ver);
      v.replace(v.find('.'), 1, "_");
      h += "#define " + upper(name) + "_FIELDS_V" + v + "(X)" + list + "\n";
    }
    if (!structs[s].min_size) continue;
    h += "#define " + min_size_macro(name) + " " +
         (first_later.empty() ? "sizeof(" + name + ")" : "offsetof(" + name + ", " + first_later + ")") +
         " /* the first version's size (rule 4) */\n";
  }
  h += functions(structs, layout);
  h += "\n#endif /* EHS_RT_PARAMS_H */\n";
  return h;
}

std::string table(const std::vector<CStruct>& structs) {
  std::string t =
      "// SPDX-License-Identifier: BSD-3-Clause\n"
      "// GENERATED by tools/gen_c_abi.cpp from the descriptions (src/rt/c_abi/c_abi_fields.hpp): do not edit.\n"
      "// For each C struct, the C field of every described field, in the order of the walk\n"
      "// describe_c(); src/rt/c_api.cpp maps C <-> C++ with it.\n";
  for (const auto& st : structs) {
    t += "\ninline constexpr ehs::rt::c_abi::Slot kSlots_" + std::string(st.name) + "[] = {\n";
    for (const auto& f : st.walk) {
      t += "    {\"" + f.c_name + "\", offsetof(" + st.name + ", " + f.c_name + "), ehs::rt::c_abi::CType::" +
           (f.c_type == "double" ? "Double" : "Int") + "},\n";
    }
    t += "};\n[[maybe_unused]] inline std::span<const ehs::rt::c_abi::Slot> slots_of(const " + std::string(st.name) +
         "*) { return kSlots_" + st.name + "; }\n";
  }
  return t;
}

std::string layout_text(const std::vector<CStruct>& structs, const std::vector<std::vector<Field>>& layout) {
  std::string l =
      "# The layout of every generated struct of the C ABI (ehs_rt.h), one field a line: struct, the ABI\n"
      "# version that added the field, C type, C name. Written by tools/gen_c_abi.cpp; fields are only appended.\n";
  for (std::size_t s = 0; s < structs.size(); ++s) {
    for (const auto& f : layout[s]) l += std::string(structs[s].name) + " " + hex(f.version) + " " + f.c_type + " " + f.c_name + "\n";
  }
  return l;
}

std::string read(const std::string& path);

/// EHS_RT_ABI_VERSION as ehs_rt.h defines it now (0 if not found).
std::uint32_t header_abi_version(const std::string& header_text) {
  const std::string key = "#define EHS_RT_ABI_VERSION ";
  const auto at = header_text.find(key);
  return at == std::string::npos ? 0u
                                 : static_cast<std::uint32_t>(std::stoul(header_text.substr(at + key.size(), 12), nullptr, 16));
}

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 3 ? argv[1] : "";
  if (mode != "--write" && mode != "--check") {
    std::cerr << "usage: ehs_gen_c_abi --write|--check SOURCE_DIR\n";
    return 2;
  }
  const std::string src = argv[2];
  const std::string layout_path = src + "/tools/c_abi_layout.txt";
  auto structs = described_structs();
  std::vector<std::vector<Field>> layout;
  std::uint32_t newest = 0;
  const std::uint32_t abi = header_abi_version(read(src + "/include/ehs/rt/ehs_rt.h"));
  if (const std::string e = resolve(structs, read_layout(layout_path), layout, newest, abi); !e.empty()) {
    std::cerr << "ehs_gen_c_abi: " << e << "\n";
    return 1;
  }
  const std::pair<std::string, std::string> files[] = {
      {src + "/include/ehs/rt/ehs_rt_params.h", header(structs, layout, newest)},
      {src + "/src/rt/c_abi/c_abi_table.inc", table(structs)},
      {src + "/src/rt/c_abi/c_abi_functions.inc", rt_functions(structs)},
      {src + "/src/config/c_abi_config.inc", config_functions(structs)},
      {layout_path, layout_text(structs, layout)},
  };
  int stale = 0;
  for (const auto& [path, text] : files) {
    if (mode == "--write") {
      std::ofstream(path, std::ios::binary) << text;
    } else if (read(path) != text) {
      std::cerr << path << " is stale: regenerate with `ehs_gen_c_abi --write " << src << "` (tools/gen_c_abi.cpp)\n";
      stale = 1;
    }
  }
  return stale;
}
