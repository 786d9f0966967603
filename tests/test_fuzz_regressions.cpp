// Inputs the fuzzers (fuzz/, docs/reliability.md "Fuzzed input surface") found to crash a
// loader or to get a non-finite value past it, kept in tests/fuzz_regressions/: each must now be
// refused with an input_error that names the file, where in it, and what is wrong.
#define VISCODEM_PNG_IMPLEMENTATION
#include "viscodem/io/png.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "viscodem/io/config.hpp"
#include "viscodem/io/json.hpp"
#include "viscodem/io/micrograph.hpp"
#include "viscodem/io/sample_file.hpp"
#include "viscodem/io/sieve_csv.hpp"
#include "viscodem/sample/image.hpp"
#include "viscodem/sample/psd.hpp"

using namespace viscodem;
using doctest::Contains;

namespace {
std::string regression(const std::string& name) {
    return std::string(VISCODEM_SOURCE_DIR) + "/tests/fuzz_regressions/" + name;
}
} // namespace

TEST_CASE("fuzz regression: TOML keys 40000 levels deep are refused, not a stack overflow") {
    // A dotted key of 40000 parts: toml++ builds and frees the tree recursively.
    const std::string path = regression("toml_deep_dotted_key.toml");
    CHECK_THROWS_WITH_AS(Config::load(path),
                         Contains((path + ": keys or tables nested deeper than 256 levels at "
                                          "'a.a.a.a.a.a.a.a.a.a")
                                      .c_str()),
                         input_error);
    CHECK_THROWS_WITH_AS(Config::load(path), Contains("(line 1)"), input_error);
    // The same depth as [table] headers and inside an inline table; 256 levels still load.
    std::string header = "[a", inline_table = "x = {b";
    for (int k = 0; k < 300; ++k) header += ".a", inline_table += ".b";
    CHECK_THROWS_WITH_AS(Config::parse("y = 1\n" + header + "]\nz = 2\n", "h.toml"),
                         Contains("h.toml: keys or tables nested deeper than 256 levels at '[a.a"),
                         input_error);
    CHECK_THROWS_WITH_AS(Config::parse(inline_table + " = 1}\n", "i.toml"), Contains("(line 1)"),
                         input_error);
    std::string deep = "[a";
    for (int k = 0; k < 254; ++k) deep += ".a";
    CHECK_NOTHROW(Config::parse(deep + "]\nz = 2\n"));
    // Dots in strings, comments and a long list of numbers are not nesting.
    const std::string dots(1000, '.');
    std::string numbers = "v = [0.5";
    for (int k = 0; k < 1000; ++k) numbers += ", 1.5";
    CHECK_NOTHROW(Config::parse("s = \"" + dots + "\"\nt = '''\n" + dots + "'''  # " + dots + "\n" +
                                numbers + "]\n"));
}

TEST_CASE("fuzz regression: JSON nested 100000 levels deep is refused, not a stack overflow") {
    const std::string path = regression("json_deep_array.json");
    // nlohmann-json parses without recursion; the depth limit is io/json.hpp's own (its parse
    // callback sees the depth, not the position).
    CHECK_THROWS_WITH_AS(
        Json::read(path),
        Contains((path + ": arrays and objects nested deeper than 256 levels").c_str()),
        input_error);
}

TEST_CASE("fuzz regression: a sample file's contact count is not trusted for memory") {
    // 'rule 0 8 4000000000 ...' asked for 32 GB of contact states before reading the file on.
    const std::string path = regression("sample_huge_contact_count.vds");
    CHECK_THROWS_WITH_AS(
        load_sample(path),
        Contains(("sample file '" + path +
                  "', line 38 (pair contact): 'rule' is not a non-negative integer")
                     .c_str()),
        input_error);
}

TEST_CASE("fuzz regression: a sample file with a NaN position is refused") {
    const std::string path = regression("sample_nan_position.vds");
    CHECK_THROWS_WITH_AS(
        load_sample(path),
        Contains(
            ("sample file '" + path + "', line 9 (body): 'nan' is not a finite number").c_str()),
        input_error);
}

TEST_CASE("fuzz regression: a micrograph size beyond int is refused before the conversion") {
    // "height_px": 7504444...4 (94 digits) was converted to int: undefined behaviour.
    const std::string path = regression("micrograph_height_px_overflow.json");
    CHECK_THROWS_WITH_AS(read_micrograph_json(path),
                         Contains((path + ": height_px must be a whole number of pixels >= 1, got "
                                          "7.504444444e+93")
                                      .c_str()),
                         input_error);
}

TEST_CASE("fuzz regression: a PNG whose first IDAT is empty") {
    // stb's memcpy into its not yet allocated buffer (null destination) is avoided; this file is
    // corrupt beyond that chunk and is refused. (UBSan, scripts/test.sh --sanitize, would report
    // the memcpy.)
    const std::string path = regression("png_empty_idat.png");
    CHECK_THROWS_WITH_AS(read_png_rgb(path), Contains(("cannot read PNG '" + path + "': ").c_str()),
                         input_error);
    CHECK_THROWS_WITH_AS(read_png_grey16(path),
                         Contains(("cannot read PNG '" + path + "': ").c_str()), input_error);

    // A valid file keeps its pixels with an empty IDAT put in front of its data.
    const std::string good =
        (std::filesystem::temp_directory_path() / "viscodem_fuzz_regression_idat.png").string();
    GreyImage16 img{3, 2, {1, 2, 3, 400, 500, 65535}};
    write_png_grey16(good, img);
    std::vector<unsigned char> bytes;
    {
        std::ifstream in(good, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    const std::size_t idat = 8 + 12 + 13; // signature, then the IHDR chunk
    const unsigned char empty_idat[12] = {0, 0, 0, 0, 'I', 'D', 'A', 'T', 0x35, 0xAF, 0x06, 0x1E};
    bytes.insert(bytes.begin() + std::ptrdiff_t(idat), std::begin(empty_idat),
                 std::end(empty_idat));
    std::ofstream(good, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    CHECK(read_png_grey16(good).value == img.value);
    std::filesystem::remove(good);
}

TEST_CASE("fuzz regression: a PNG chunk longer than the file is refused before stb allocates") {
    // 359 bytes whose second IDAT claims 1417174554 bytes: stb grew its buffer to 2 GB first.
    const std::string path = regression("png_idat_past_end.png");
    const std::string why = "cannot read PNG '" + path +
                            "': its 'IDAT' chunk at byte 302 claims 1417174554 bytes of data, but "
                            "the file ends 49 bytes after the chunk's header: truncated or corrupt";
    CHECK_THROWS_WITH_AS(read_png_rgb(path), why.c_str(), input_error);
    CHECK_THROWS_WITH_AS(read_png_grey16(path), why.c_str(), input_error);
    // An empty first IDAT cut off after its header: stb's null memcpy again, had it been passed.
    const std::string cut = regression("png_cut_empty_idat.png");
    CHECK_THROWS_WITH_AS(read_png_rgb(cut),
                         ("cannot read PNG '" + cut +
                          "': its 'IDAT' chunk at byte 33 claims 0 bytes of data, but the file "
                          "ends 3 bytes after the chunk's header: truncated or corrupt")
                             .c_str(),
                         input_error);
}

TEST_CASE("fuzz regression: sieves at 100 % below the largest keep the fines-free curve valid") {
    // 0.6 mm and 6 mm both pass 100 %: rescaled without the fines, 0.6 mm came out a rounding
    // above 100 % and the curve failed its own validation.
    const SieveCurve c = read_sieve_csv(regression("psd_two_sieves_at_100.csv"));
    const SieveCurve f = without_fines(c);
    CHECK_NOTHROW(f.validate("without fines"));
    for (double p : f.passing) CHECK(p <= 100.0);
    CHECK_FALSE(sizes_by_mass(f, 1e-6, 0.785, 1).empty());
}

TEST_CASE("JSON \\u escapes take exactly four hexadecimal digits") {
    // Found while writing the JSON harness: "\u12" was read as U+0012 and the closing quote
    // skipped, so the string ran on into the next key.
    CHECK_THROWS_WITH_AS(Json::parse("{\"a\": \"\\u12\", \"b\": 1}", "m.json"),
                         Contains("m.json: line 1, column 12: syntax error while parsing value - "
                                  "invalid string: '\\u' must be followed by 4 hex digits"),
                         input_error);
    CHECK(Json::parse("\"\\u00e9\"", "m.json").string() == "\xc3\xa9");
}

TEST_CASE("JSON errors name the file, the line and column, the key and the wrong type") {
    const auto error_of = [](auto&& f) {
        try {
            f();
        } catch (const input_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    // Syntax: nlohmann's line and column, after the file.
    CHECK(error_of([] {
              Json::parse("{\"a\": 1,\n \"b\": [1, 2,]}", "m.json");
          }).starts_with("m.json: line 2, column 13: syntax error"));
    // A number beyond double: refused, not infinity.
    CHECK(error_of([] { Json::parse("{\"a\": 1e999}", "m.json"); }) ==
          "m.json: number overflow parsing '1e999'");
    // A key twice in one object, at any depth: refused, named with its object.
    CHECK(error_of([] { Json::parse("{\"a\": 1, \"a\": 2}", "m.json"); }) ==
          "m.json: duplicate key 'a'");
    CHECK(error_of([] { Json::parse("{\"p\": {\"q\": [0, {\"x\": 1, \"x\": 2}]}}", "m.json"); }) ==
          "m.json: p.q[1]: duplicate key 'x'");
    CHECK_NOTHROW(Json::parse("{\"p\": {\"x\": 1}, \"q\": {\"x\": 1}}", "m.json"));
    // Lookups: the place of the value, the missing key, the type wanted and the type found.
    const Json j = Json::parse("{\"n\": 1, \"phases\": {\"quartz\": [1, \"x\"]}}", "m.json");
    CHECK(error_of([&] { j.at("pixel_size_m"); }) == "m.json: missing key 'pixel_size_m'");
    CHECK(error_of([&] { j.at("n").string(); }) == "m.json: n must be a string, not a number");
    CHECK(error_of([&] { j.at("phases").at("quartz")[1].number(); }) ==
          "m.json: phases.quartz[1] must be a number, not a string");
    CHECK(error_of([&] { j.at("phases").at("quartz")[2]; }) ==
          "m.json: phases.quartz: index 2 out of an array of 2");
    CHECK(j.at("phases").at("quartz")[0].number() == 1.0);
    CHECK(Json::parse("2.5e-6", "m.json").number() == 2.5e-6);
}

TEST_CASE("JSON written by write_json escapes every control character and reads back") {
    // The report writer once escaped only quotes and backslashes: a newline or a tab in a path
    // made report.json invalid JSON.
    std::string text = "quote \" backslash \\ newline \n tab \t";
    for (char c = 1; c < 0x20; ++c) text += c;
    const std::string path =
        (std::filesystem::temp_directory_path() / "viscodem_write_json.json").string();
    nlohmann::ordered_json doc;
    doc["source"] = text;
    doc["not_finite"] = std::numeric_limits<double>::quiet_NaN();
    doc["values"] = {1.5, 2.5};
    write_json(path, doc);
    std::ifstream in(path, std::ios::binary);
    const std::string raw((std::istreambuf_iterator<char>(in)), {});
    for (char c : raw) CHECK((c == '\n' || static_cast<unsigned char>(c) >= 0x20));
    const Json back = Json::read(path);
    CHECK(back.at("source").string() == text);
    CHECK(back.at("not_finite").kind() == Json::Kind::null);
    CHECK(back.at("values")[1].number() == 2.5);
    // Bytes that are not UTF-8 become U+FFFD rather than a refusal to write the report.
    doc["source"] = std::string("a\xff");
    write_json(path, doc);
    CHECK(Json::read(path).at("source").string() == "a\xef\xbf\xbd");
    std::filesystem::remove(path);
}
