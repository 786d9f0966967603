#pragma once
// Strict TOML configs: every key read is recorded, and finish() rejects any key nobody asked for,
// so a misspelt key is an error that names it, never a silently ignored default.
//
//   viscodem::Config cfg = viscodem::Config::load("run.toml");
//   double r = cfg.get_or("radius_m", 0.05);          // optional, documented default
//   double k = cfg.table("normal").get<double>("maxwell_stiffness_N_per_m");  // required
//   double mu = cfg.get_in("friction", 0.5, 0.0, 10.0);  // "run.toml: friction must be in ..."
//   std::size_t n = cfg.get_count("cycles", 5, 2, 100000); // -1 refused, never wrapped
//   cfg.finish();                                      // unknown keys -> input_error
// Needs toml++ (Debian libtomlplusplus-dev; link tomlplusplus::tomlplusplus).
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "viscodem/core/error.hpp"

namespace viscodem {

class Config {
public:
    /// An empty config: every value takes its default.
    Config() : owned_(std::make_shared<toml::table>()), table_(owned_.get()) {}

    static Config load(const std::string& path) {
        try {
            Config c;
            *c.owned_ = toml::parse_file(path);
            c.where_ = path;
            return c;
        } catch (const toml::parse_error& e) {
            throw input_error(
                detail::concat(path, ": ", e.description(), " (line ", e.source().begin.line, ")"));
        }
    }
    static Config parse(std::string_view text, std::string where = "config") {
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

    bool has(const std::string& key) const { return table_->contains(key); }
    /// Whether the key is given as an array (a key that takes a number or one per entry).
    bool is_array(const std::string& key) const { return has(key) && (*table_)[key].is_array(); }

    /// A required value; numbers may be written as integers where a double is asked.
    template <class T>
    T get(const std::string& key) {
        if (!has(key)) throw input_error(detail::concat(where_, ": missing key '", path(key), "'"));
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
            throw input_error(detail::concat(where_, ": ", path(key), " must be in [", lo, ", ", hi,
                                             "], got ", v));
        return v;
    }
    /// An optional finite number > 0 (strictly).
    double get_positive(const std::string& key, double fallback) {
        if (!has(key)) return get_or(key, fallback);
        const double v = read<double>(key);
        if (!(std::isfinite(v) && v > 0.0))
            throw input_error(detail::concat(where_, ": ", path(key), " must be > 0, got ", v));
        return v;
    }
    /// An optional integer in [lo, hi], checked before it is narrowed (a negative count would
    /// otherwise wrap around to a huge unsigned one).
    std::int64_t get_integer_in(const std::string& key, std::int64_t fallback, std::int64_t lo,
                                std::int64_t hi) {
        if (!has(key)) return get_or(key, fallback);
        const auto v = read<std::int64_t>(key);
        if (v < lo || v > hi)
            throw input_error(detail::concat(where_, ": ", path(key), " must be in [", lo, ", ", hi,
                                             "], got ", v));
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
            auto* t = (*table_)[key].as_table();
            if (!t)
                throw input_error(detail::concat(where_, ": '", path(key), "' must be a table"));
            child->table_ = t;
        }
        return *child;
    }

    /// Throws naming the first key that no get/get_or/table asked for, here or in a sub-table.
    void finish() const {
        for (const auto& [k, v] : *table_) {
            const std::string key(k.str());
            if (!used_.count(key))
                throw input_error(detail::concat(where_, ": unknown key '", path(key), "'"));
        }
        for (const auto& [k, c] : children_) c->finish();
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

private:
    template <class T>
    T read(const std::string& key) {
        used_.insert(key);
        const toml::node& n = *(*table_)[key].node();
        if constexpr (std::is_same_v<T, double>) {
            if (auto v = n.value<double>()) return *v;
            fail(key, "a number");
        } else if constexpr (std::is_same_v<T, bool>) {
            if (auto v = n.value<bool>()) return *v;
            fail(key, "true or false");
        } else if constexpr (std::is_integral_v<T>) {
            if (n.is_integer()) return static_cast<T>(*n.value<std::int64_t>());
            fail(key, "an integer");
        } else if constexpr (std::is_same_v<T, std::string>) {
            if (auto v = n.value<std::string>()) return *v;
            fail(key, "a string");
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            const auto* arr = n.as_array();
            if (!arr) fail(key, "an array of numbers");
            std::vector<double> out;
            for (const auto& e : *arr) {
                auto v = e.value<double>();
                if (!v) fail(key, "an array of numbers");
                out.push_back(*v);
            }
            return out;
        } else {
            static_assert(sizeof(T) == 0, "Config::get supports double, bool, integers, "
                                          "std::string and std::vector<double>");
        }
        return T{};
    }
    [[noreturn]] void fail(const std::string& key, const char* expected) const {
        throw input_error(detail::concat(where_, ": '", path(key), "' must be ", expected));
    }

    std::shared_ptr<toml::table> owned_;
    toml::table* table_ = nullptr;
    std::string where_ = "config";
    std::string prefix_;
    std::set<std::string> used_;
    std::map<std::string, std::unique_ptr<Config>> children_;
};

} // namespace viscodem
