#pragma once
// JSON with nlohmann-json (Debian nlohmann-json3-dev; the io component): metadata files read (a
// micrograph's pixel size and phase colours) and reports written (write_json). Json is a value of
// a parsed document that knows where it sits ("meta.json: phases.quartz[2]"), so that every error
// names the file and the key: a syntax error the line and column nlohmann reports, a lookup the
// missing key or the wrong type. Stricter than nlohmann alone: a key that appears twice in one
// object is refused (nlohmann keeps the last, which would let a typo'd copy override silently),
// and so is nesting deeper than max_depth levels (metadata nests a few; a document of ten
// thousand '[' is an attack or a corrupt file).
#include <cstddef>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "viscodem/core/error.hpp"

namespace viscodem {

class Json {
public:
    enum class Kind { null, boolean, number, string, array, object };
    /// Arrays and objects nested deeper than this are refused.
    static constexpr std::size_t max_depth = 256;

    Kind kind() const {
        switch (v_->type()) {
        case nlohmann::json::value_t::boolean:
            return Kind::boolean;
        case nlohmann::json::value_t::number_integer:
        case nlohmann::json::value_t::number_unsigned:
        case nlohmann::json::value_t::number_float:
            return Kind::number;
        case nlohmann::json::value_t::string:
            return Kind::string;
        case nlohmann::json::value_t::array:
            return Kind::array;
        case nlohmann::json::value_t::object:
            return Kind::object;
        default:
            return Kind::null;
        }
    }
    bool is_number() const { return kind() == Kind::number; }
    bool is_object() const { return kind() == Kind::object; }
    bool has(const std::string& key) const { return is_object() && v_->contains(key); }

    /// Member of an object.
    Json at(const std::string& key) const {
        expect(Kind::object, "an object");
        const auto it = v_->find(key);
        if (it == v_->end()) throw input_error(detail::concat(where_, ": missing key '", key, "'"));
        return {doc_, &*it, member_where(key)};
    }
    Json operator[](std::size_t k) const {
        expect(Kind::array, "an array");
        if (k >= v_->size())
            throw input_error(
                detail::concat(where_, ": index ", k, " out of an array of ", v_->size()));
        return {doc_, &(*v_)[k], detail::concat(where_, "[", k, "]")};
    }
    std::size_t size() const {
        if (kind() != Kind::array) expect(Kind::object, "an array or an object");
        return v_->size();
    }
    double number() const {
        expect(Kind::number, "a number");
        return v_->get<double>();
    }
    const std::string& string() const {
        expect(Kind::string, "a string");
        return v_->get_ref<const std::string&>();
    }
    bool boolean() const {
        expect(Kind::boolean, "true or false");
        return v_->get<bool>();
    }
    /// The members of an object, by key.
    std::vector<std::pair<std::string, Json>> members() const {
        expect(Kind::object, "an object");
        std::vector<std::pair<std::string, Json>> out;
        for (auto it = v_->begin(); it != v_->end(); ++it)
            out.push_back({it.key(), Json{doc_, &it.value(), member_where(it.key())}});
        return out;
    }
    /// Where this value sits, e.g. "meta.json: phases.quartz"; the document itself: the source.
    const std::string& where() const { return where_; }
    /// The nlohmann value, for what this class does not wrap.
    const nlohmann::json& value() const { return *v_; }

    /// Parses `text`; `source` names it in errors (a file name).
    static Json parse(const std::string& text, const std::string& source) {
        auto doc = std::make_shared<nlohmann::json>();
        Checks checks{source, {}};
        try {
            *doc = nlohmann::json::parse(
                text, [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
                    return checks(depth, event, parsed);
                });
        } catch (const nlohmann::json::parse_error& e) {
            // "[json.exception.parse_error.101] parse error at line 1, column 13: syntax error
            // ...": the source first, then nlohmann's own words from the position on.
            std::string what = e.what();
            const std::string at = "parse error at ";
            const auto p = what.find(at);
            what = p == std::string::npos ? what : what.substr(p + at.size());
            throw input_error(detail::concat(source, ": ", printable(what)));
        } catch (const nlohmann::json::exception& e) {
            // Other refusals carry no position, e.g. "number overflow parsing '1e999'".
            std::string what = e.what();
            const auto p = what.find("] ");
            what = p == std::string::npos ? what : what.substr(p + 2);
            throw input_error(detail::concat(source, ": ", printable(what)));
        }
        const nlohmann::json* root = doc.get();
        return {std::move(doc), root, source};
    }
    static Json read(const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw input_error(detail::concat("cannot read '", path, "'"));
        std::stringstream ss;
        ss << in.rdbuf();
        return parse(ss.str(), path);
    }

private:
    Json(std::shared_ptr<const nlohmann::json> doc, const nlohmann::json* v, std::string where)
        : doc_(std::move(doc)), v_(v), where_(std::move(where)) {}

    void expect(Kind k, const char* what) const {
        if (kind() != k)
            throw input_error(detail::concat(where_, " must be ", what, ", not ", type_name()));
    }
    std::string type_name() const {
        switch (kind()) {
        case Kind::null:
            return "null";
        case Kind::boolean:
            return "a boolean";
        case Kind::number:
            return "a number";
        case Kind::string:
            return "a string";
        case Kind::array:
            return "an array";
        default:
            return "an object";
        }
    }
    /// Members of the document itself are "source: key"; deeper ones "source: a.b".
    std::string member_where(const std::string& key) const {
        return v_ == doc_.get() ? detail::concat(where_, ": ", key)
                                : detail::concat(where_, ".", key);
    }
    /// nlohmann quotes what it last read, which may hold bytes of any value.
    static std::string printable(std::string s) {
        for (char& c : s)
            if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
                c = '?';
        return s;
    }

    /// The parse callback: refuses nesting beyond max_depth and a key repeated in one object,
    /// naming the object as Json::where would.
    struct Checks {
        struct Open {
            bool array = false;
            std::size_t index = 0;      ///< arrays: the element being read
            std::string key;            ///< objects: the member being read
            std::set<std::string> keys; ///< objects: the keys read so far
        };
        const std::string& source;
        std::vector<Open> open; ///< the containers around the parser, outermost first

        std::string where() const {
            std::string w = source;
            for (std::size_t k = 0; k + 1 < open.size(); ++k)
                w += open[k].array ? detail::concat("[", open[k].index, "]")
                                   : (k == 0 ? ": " : ".") + open[k].key;
            return w;
        }
        void element_read() {
            if (!open.empty() && open.back().array) ++open.back().index;
        }
        bool operator()(int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
            using E = nlohmann::json::parse_event_t;
            switch (event) {
            case E::object_start:
            case E::array_start:
                // depth: the containers around this one.
                if (std::size_t(depth) >= max_depth)
                    throw input_error(detail::concat(source,
                                                     ": arrays and objects nested deeper "
                                                     "than ",
                                                     max_depth, " levels"));
                open.push_back({event == E::array_start, 0, {}, {}});
                break;
            case E::object_end:
            case E::array_end:
                open.pop_back();
                element_read();
                break;
            case E::key: {
                const std::string& k = parsed.get_ref<const std::string&>();
                if (!open.back().keys.insert(k).second)
                    throw input_error(
                        detail::concat(where(), ": duplicate key '", printable(k), "'"));
                open.back().key = k;
                break;
            }
            case E::value:
                element_read();
                break;
            }
            return true;
        }
    };

    std::shared_ptr<const nlohmann::json> doc_;
    const nlohmann::json* v_;
    std::string where_;
};

/// Writes `doc` to `path`, two spaces per level: strings escaped as JSON wants (quotes,
/// backslashes and every control character), bytes that are not UTF-8 replaced by U+FFFD, and
/// numbers that are not finite written as null.
inline void write_json(const std::string& path, const nlohmann::ordered_json& doc) {
    std::ofstream f(path, std::ios::binary);
    if (!f) throw input_error(detail::concat("cannot write '", path, "'"));
    f << doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
    f.close();
    if (!f) throw input_error(detail::concat("writing '", path, "' failed"));
}

} // namespace viscodem
