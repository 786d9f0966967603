#pragma once
// Strict TOML configs: every key read is recorded, and finish() rejects any key nobody asked for,
// so a misspelt key is an error that names it, never a silently ignored default.
//
//   viscodem::Config cfg = viscodem::Config::load("run.toml");
//   double r = cfg.get_or("radius_m", 0.05);          // optional, documented default
//   double k = cfg.table("normal").get<double>("maxwell_stiffness_N_per_m");  // required
//   double mu = cfg.get_in("friction", 0.5, 0.0, 10.0);  // "run.toml: friction must be in ..."
//   std::size_t n = cfg.get_count("cycles", 5, 2, 100000); // -1 refused, never wrapped
//   for (Config* s : cfg.tables("stages")) s->get<double>("duration_s");  // [[stages]] tables
//   if (bad(r)) throw cfg.key_error("radius_m", "radius_m ...");  // same file and line form
//   cfg.finish();                                      // unknown keys -> input_error
//
// Every error about a key given in the file names the file, the key with its table path, the
// value and the key's line: "run.toml: friction must be in [0, 10], got -1 (line 7)". An unknown
// key also gets the nearest key the program read from that table ("did you mean 'time_step_s'?"),
// or the same key in another table (a top-level key written below a [table] header lands there).
// Needs toml++ (Debian libtomlplusplus-dev; link tomlplusplus::tomlplusplus).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "viscodem/core/error.hpp"

namespace viscodem {

namespace detail {
/// Optimal string alignment distance: Levenshtein with adjacent transpositions counted as one
/// edit, the commonest typing slip ("tiem" for "time").
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::size_t> prev2(m + 1), prev(m + 1), cur(m + 1);
    std::iota(prev.begin(), prev.end(), std::size_t(0));
    for (std::size_t i = 1; i <= n; ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= m; ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                cur[j] = std::min(cur[j], prev2[j - 2] + 1);
        }
        std::swap(prev2, prev);
        std::swap(prev, cur);
    }
    return prev[m];
}

/// The keys of `candidates` nearest to `key`, if near enough to be a slip rather than another
/// word: at most one edit per three characters of the key, so "n" never suggests "x" and
/// "tme_step_s" suggests "time_step_s". Ties are all returned (sorted).
inline std::vector<std::string> nearest_keys(const std::string& key,
                                             const std::set<std::string>& candidates) {
    const std::size_t limit = key.size() / 3;
    std::size_t best = limit + 1;
    std::vector<std::string> out;
    for (const auto& c : candidates) {
        if (c == key) continue;
        const std::size_t d = edit_distance(key, c);
        if (d > limit) continue;
        if (d < best) {
            best = d;
            out.clear();
        }
        if (d == best) out.push_back(c);
    }
    return out;
}

struct TomlNesting {
    std::size_t depth = 0, line = 1; ///< the bound, and the line where it is reached
    std::size_t line_begin = 0;      ///< offset of that line in the text
};
/// An upper bound on how deep the tables of a TOML text nest.
/// toml++ limits nested arrays and inline tables (TOML_MAX_NESTED_VALUES) but not dotted keys
/// and [table.headers], and it builds, walks and frees its tree recursively: some ten thousand
/// dotted parts overflow the stack (fuzz/fuzz_config). Each level below the first takes a '.'
/// in a key or an open bracket, so the bound counts the dots of the last header plus the dots
/// and brackets still open (a ',' or a line end closes off a value's dots). Strings and comments
/// are skipped; the dot of a value such as 1.5 counts, which only loosens the bound by one.
inline TomlNesting toml_nesting_bound(std::string_view s) {
    TomlNesting worst;
    std::size_t header = 0, dots = 0, line = 1, line_begin = 0;
    std::vector<std::size_t> open; // `dots` when each bracket opened
    bool in_header = false, line_start = true;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const char c = s[i];
        if (c == '\n') {
            ++line;
            line_begin = i + 1;
            line_start = true;
            if (open.empty()) dots = 0;
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r') continue;
        const bool was_line_start = line_start;
        line_start = false;
        if (c == '#') {
            while (i + 1 < s.size() && s[i + 1] != '\n') ++i;
        } else if (c == '"' || c == '\'') {
            const std::string_view triple = c == '"' ? "\"\"\"" : "\'\'\'";
            const bool multi = s.substr(i, 3) == triple;
            std::size_t j = i + (multi ? 3 : 1);
            for (; j < s.size(); ++j) {
                if (c == '"' && s[j] == '\\') {
                    ++j;
                    if (j < s.size() && s[j] == '\n') {
                        ++line;
                        line_begin = j + 1;
                    }
                } else if (s[j] == '\n') {
                    if (!multi) break; // unterminated; toml++ refuses it
                    ++line;
                    line_begin = j + 1;
                } else if (!multi && s[j] == c) {
                    break;
                } else if (multi && s.substr(j, 3) == triple) {
                    j += 2;
                    while (j + 1 < s.size() && s[j + 1] == c) ++j; // "" before the end is text
                    break;
                }
            }
            i = j < s.size() && s[j] == '\n' ? j - 1 : j;
        } else if (in_header) {
            if (c == '.') ++header;
            if (c == ']' && !(i + 1 < s.size() && s[i + 1] == ']')) in_header = false;
        } else if (c == '[' && open.empty() && was_line_start) {
            in_header = true;
            header = 0;
            if (i + 1 < s.size() && s[i + 1] == '[') ++i; // [[array of tables]]
        } else if (c == '.') {
            ++dots;
        } else if (c == '[' || c == '{') {
            open.push_back(dots);
        } else if ((c == ']' || c == '}') && !open.empty()) {
            dots = open.back();
            open.pop_back();
        } else if (c == ',') {
            dots = open.empty() ? 0 : open.back();
        }
        const std::size_t bound = 1 + header + dots + open.size();
        if (bound > worst.depth) worst = {bound, line, line_begin};
    }
    return worst;
}

} // namespace detail

class Config {
public:
    /// An empty config: every value takes its default.
    Config() : owned_(std::make_shared<toml::table>()), table_(owned_.get()) {}

    static Config load(const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw input_error(detail::concat(path, ": cannot be opened for reading"));
        std::ostringstream text;
        text << in.rdbuf();
        return parse(text.str(), path);
    }
    static Config parse(std::string_view text, std::string where = "config") {
        // Deeper than toml++'s own limit for arrays, the tree would overflow the stack.
        constexpr std::size_t deepest = TOML_MAX_NESTED_VALUES;
        const detail::TomlNesting n = detail::toml_nesting_bound(text);
        if (n.depth > deepest) {
            std::string start(text.substr(n.line_begin, 40));
            start = start.substr(0, start.find('\n')) + "...";
            throw input_error(detail::concat(where, ": keys or tables nested deeper than ", deepest,
                                             " levels at '", start, "' (line ", n.line, ")"));
        }
        try {
            Config c;
            *c.owned_ = toml::parse(text);
            c.where_ = std::move(where);
            return c;
        } catch (const toml::parse_error& e) {
            throw input_error(detail::concat(where, ": ", e.description(), " (line ",
                                             e.source().begin.line, ")"));
        }
    }

    /// A config over a table built in code (an array entry, tables merged) and read as one
    /// loaded from `where`, its keys named prefix + key in messages. Keys copied from a loaded
    /// table keep their lines.
    static Config of(toml::table t, std::string where, std::string prefix = "") {
        Config c;
        *c.owned_ = std::move(t);
        c.where_ = std::move(where);
        c.prefix_ = std::move(prefix);
        return c;
    }

    bool has(const std::string& key) const { return table_->contains(key); }
    /// The key's TOML node as written (null where absent), for a reader that takes a structure
    /// no getter reads (an array of tables); the key counts as read. What the caller builds of
    /// it should be read through Config::of, so that its keys are checked there.
    const toml::node* take(const std::string& key) {
        used_.insert(key);
        return table_->get(key);
    }
    /// Every key of this table counts as read: for a table whose keys a reader checks through
    /// another Config (this table merged into others).
    void take_all() {
        for (const auto& [k, v] : *table_) used_.insert(std::string(k.str()));
    }
    /// The table as written.
    const toml::table& as_toml() const { return *table_; }
    /// Whether the key is given as an array (a key that takes a number or one per entry).
    bool is_array(const std::string& key) const { return has(key) && (*table_)[key].is_array(); }

    /// A required value; numbers may be written as integers where a double is asked.
    template <class T>
    T get(const std::string& key) {
        if (!has(key)) {
            std::string hint;
            std::set<std::string> given;
            for (const auto& [k, v] : *table_)
                if (!used_.count(std::string(k.str()))) given.insert(std::string(k.str()));
            for (const auto& g : detail::nearest_keys(key, given))
                hint += detail::concat(hint.empty() ? "; the file has '" : ", '", path(g), "'",
                                       location(g));
            if (header_) hint += detail::concat(" (in the table from line ", *header_, ")");
            throw input_error(detail::concat(where_, ": missing key '", path(key), "'", hint));
        }
        return read<T>(key);
    }
    template <class T>
    T get_or(const std::string& key, T fallback) {
        if (!has(key)) {
            used_.insert(key);
            return fallback;
        }
        return read<T>(key);
    }
    /// An optional finite number in [lo, hi]; a given value outside is an error naming the key
    /// and the value (the fallback is taken as it is).
    double get_in(const std::string& key, double fallback, double lo, double hi) {
        if (!has(key)) return get_or(key, fallback);
        const double v = read<double>(key);
        if (!(std::isfinite(v) && v >= lo && v <= hi))
            throw key_error(key,
                            detail::concat(path(key), " must be in [", lo, ", ", hi, "], got ", v));
        return v;
    }
    /// An optional finite number > 0 (strictly).
    double get_positive(const std::string& key, double fallback) {
        if (!has(key)) return get_or(key, fallback);
        const double v = read<double>(key);
        if (!(std::isfinite(v) && v > 0.0))
            throw key_error(key, detail::concat(path(key), " must be > 0, got ", v));
        return v;
    }
    /// An optional integer in [lo, hi], checked before it is narrowed (a negative count would
    /// otherwise wrap around to a huge unsigned one).
    std::int64_t get_integer_in(const std::string& key, std::int64_t fallback, std::int64_t lo,
                                std::int64_t hi) {
        if (!has(key)) return get_or(key, fallback);
        const auto v = read<std::int64_t>(key);
        if (v < lo || v > hi)
            throw key_error(key,
                            detail::concat(path(key), " must be in [", lo, ", ", hi, "], got ", v));
        return v;
    }
    /// An optional count (size_t) in [lo, hi].
    std::size_t get_count(const std::string& key, std::size_t fallback, std::size_t lo,
                          std::size_t hi) {
        return std::size_t(
            get_integer_in(key, std::int64_t(fallback), std::int64_t(lo), std::int64_t(hi)));
    }
    /// A sub-table, owned by this config; missing gives an empty one (its keys take their
    /// defaults). finish() of the parent checks it too.
    Config& table(const std::string& key) {
        used_.insert(key);
        auto& child = children_[key];
        if (child) return *child;
        child = std::make_unique<Config>();
        child->where_ = where_;
        child->prefix_ = path(key) + ".";
        if (has(key)) {
            const toml::node& n = *(*table_)[key].node();
            auto* t = (*table_)[key].as_table();
            if (!t) {
                // Not kept: a second table(key) would otherwise hand back the empty stand-in.
                children_.erase(key);
                throw key_error(
                    key, detail::concat("'", path(key), "' must be a table, got ", describe(n)));
            }
            child->table_ = t;
        }
        return *child;
    }

    /// The tables of an array of tables (`[[key]]` headers), in the order of the file, each
    /// owned by this config like table(key) and named key[1], key[2], ... (from 1, as a reader
    /// counts them) in messages; a key missing from one of them names the line of its header.
    /// Missing gives none. finish() of the parent checks them too.
    std::vector<Config*> tables(const std::string& key) {
        used_.insert(key);
        std::vector<Config*> out;
        if (!has(key)) return out;
        const toml::node& n = *(*table_)[key].node();
        toml::array* arr = (*table_)[key].as_array();
        if (!arr || !arr->is_array_of_tables())
            throw key_error(key, detail::concat("'", path(key), "' must be an array of tables ([[",
                                                path(key), "]] headers), got ", describe(n)));
        for (std::size_t i = 0; i < arr->size(); ++i) {
            const std::string name = detail::concat(key, "[", i + 1, "]");
            auto& child = children_[name];
            if (!child) {
                child = std::make_unique<Config>();
                child->where_ = where_;
                child->prefix_ = path(name) + ".";
                child->table_ = (*arr)[i].as_table();
                if (const std::size_t l = (*arr)[i].source().begin.line; l > 0) child->header_ = l;
            }
            out.push_back(child.get());
        }
        return out;
    }

    /// The line of this table's header, for a table of an array of tables (tables()); none
    /// otherwise.
    std::optional<std::size_t> header_line() const { return header_; }

    /// Throws naming every key that no get/get_or/table asked for, here or in a sub-table, one
    /// line each in the order of the file.
    void finish() const {
        std::vector<const Config*> tree;
        collect(tree);
        std::vector<std::pair<std::size_t, std::string>> unknown; // (line, message)
        for (const Config* c : tree) c->unknown_keys(tree, unknown);
        if (unknown.empty()) return;
        std::stable_sort(unknown.begin(), unknown.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        std::string msg;
        for (const auto& [line, text] : unknown) msg += (msg.empty() ? "" : "\n") + text;
        throw input_error(msg);
    }
    const std::string& where() const { return where_; }
    /// The table as TOML text, keys sorted: equal for equal content however it was written
    /// (a fingerprint of the inputs a saved state came from).
    std::string canonical_text() const {
        std::ostringstream out;
        out << toml::toml_formatter(*table_);
        return out.str();
    }
    std::string path(const std::string& key) const { return prefix_ + key; }

    /// The line of `key` in the file; none where the key is not given (or the table was built
    /// in code).
    std::optional<std::size_t> line(const std::string& key) const {
        const auto it = table_->find(key);
        if (it == table_->end()) return std::nullopt;
        std::size_t l = it->first.source().begin.line;
        if (l == 0) l = it->second.source().begin.line;
        if (l == 0) return std::nullopt;
        return l;
    }
    /// "FILE: message (line N)": for the checks a program makes on a value it read here, so that
    /// its errors point into the file as the built-in ones do. The message should name
    /// path(key) and the value.
    input_error key_error(const std::string& key, std::string_view message) const {
        return input_error(detail::concat(where_, ": ", message, location(key)));
    }

private:
    template <class T>
    T read(const std::string& key) {
        used_.insert(key);
        const toml::node& n = *(*table_)[key].node();
        if constexpr (std::is_same_v<T, double>) {
            if (auto v = n.value<double>()) return *v;
            fail(key, n, "a number");
        } else if constexpr (std::is_same_v<T, bool>) {
            // Exact: value<bool>() would take any integer (flag = 4) as true.
            if (auto v = n.value_exact<bool>()) return *v;
            fail(key, n, "true or false");
        } else if constexpr (std::is_integral_v<T>) {
            if (n.is_integer()) return static_cast<T>(*n.value<std::int64_t>());
            fail(key, n, "an integer");
        } else if constexpr (std::is_same_v<T, std::string>) {
            if (auto v = n.value<std::string>()) return *v;
            fail(key, n, "a string");
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            const auto* arr = n.as_array();
            if (!arr) fail(key, n, "an array of numbers");
            std::vector<double> out;
            for (const auto& e : *arr) {
                auto v = e.value<double>();
                if (!v) fail(key, n, "an array of numbers");
                out.push_back(*v);
            }
            return out;
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
            const auto* arr = n.as_array();
            if (!arr) fail(key, n, "an array of strings");
            std::vector<std::string> out;
            for (const auto& e : *arr) {
                auto v = e.value<std::string>();
                if (!v) fail(key, n, "an array of strings");
                out.push_back(*v);
            }
            return out;
        } else {
            static_assert(sizeof(T) == 0, "Config::get supports double, bool, integers, "
                                          "std::string, std::vector<double> and "
                                          "std::vector<std::string>");
        }
        return T{};
    }
    [[noreturn]] void fail(const std::string& key, const toml::node& n,
                           const char* expected) const {
        throw key_error(
            key, detail::concat("'", path(key), "' must be ", expected, ", got ", describe(n)));
    }
    std::string location(const std::string& key) const {
        const auto l = line(key);
        return l ? detail::concat(" (line ", *l, ")") : std::string();
    }
    /// The value as written, on one line and short enough for a message.
    static std::string describe(const toml::node& n) {
        if (n.is_table()) return "a table";
        std::string text;
        if (auto v = n.value_exact<double>()) {
            text = detail::concat(*v);
        } else {
            std::ostringstream os;
            os << toml::toml_formatter(n);
            for (char c : os.str()) {
                const bool space = c == '\n' || c == '\r' || c == '\t' || c == ' ';
                if (!space || (!text.empty() && text.back() != ' ')) text += space ? ' ' : c;
            }
        }
        constexpr std::size_t longest = 60;
        if (text.size() > longest) text = text.substr(0, longest - 3) + "...";
        return text;
    }

    void collect(std::vector<const Config*>& tree) const {
        tree.push_back(this);
        for (const auto& [k, c] : children_) c->collect(tree);
    }
    void unknown_keys(const std::vector<const Config*>& tree,
                      std::vector<std::pair<std::size_t, std::string>>& out) const {
        for (const auto& [k, v] : *table_) {
            const std::string key(k.str());
            if (used_.count(key)) continue;
            std::string msg = detail::concat(where_, ": unknown key '", path(key), "'");
            msg += v.is_table() ? ", a table" : " = " + describe(v);
            msg += location(key);
            std::vector<std::string> hints;
            for (const auto& s : detail::nearest_keys(key, used_)) hints.push_back(path(s));
            bool above = false;
            if (hints.empty()) {
                // The same key read from another table: most often a top-level key written below
                // a [table] header, which TOML puts into that table.
                for (const Config* c : tree)
                    if (c != this && c->used_.count(key)) {
                        hints.push_back(c->path(key));
                        above = above || prefix_.starts_with(c->prefix_);
                    }
            }
            for (std::size_t h = 0; h < hints.size(); ++h)
                msg += detail::concat(h == 0 ? "; did you mean '" : "' or '", hints[h]);
            if (!hints.empty()) msg += "'?";
            if (above) msg += " (keys below a [table] header belong to that table)";
            out.emplace_back(line(key).value_or(0), std::move(msg));
        }
    }

    std::shared_ptr<toml::table> owned_;
    toml::table* table_ = nullptr;
    std::string where_ = "config";
    std::string prefix_;
    std::set<std::string> used_;
    std::map<std::string, std::unique_ptr<Config>> children_;
    std::optional<std::size_t> header_; ///< the [[header]] line of an array-of-tables element
};

} // namespace viscodem
