// The lexical layer of the keyword reader: formats, numbers, parameters, includes, and the text of
// every error message (STYLE.md §4: tests assert on the message).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "underride/fe/io/keyword_reader.hpp"

#include "error_text.hpp"

using namespace underride;
using namespace underride::fe::io;

namespace {
using test::ErrorOf;
using test::Has;

constexpr FieldDef kNodeLayout[] = {{"NID", 8}, {"X", 16}, {"Y", 16}, {"Z", 16}, {"TC", 8}, {"RC", 8}};
constexpr FieldDef kTen[] = {{"A", 10}, {"B", 10}, {"C", 10}, {"D", 10}};

std::filesystem::path TempDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("underride_fe_io_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
void Write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}
}  // namespace

TEST_CASE("Fortran-style numbers", "[fe_io][lexer]") {
  CHECK(*ParseFortranReal("1.5") == 1.5);
  CHECK(*ParseFortranReal("-2.") == -2.0);
  CHECK(*ParseFortranReal(".5") == 0.5);
  CHECK(*ParseFortranReal("1.0e3") == 1000.0);
  CHECK(*ParseFortranReal("1.0E+3") == 1000.0);
  CHECK(*ParseFortranReal("1.0d3") == 1000.0);
  CHECK(*ParseFortranReal("1.0D-3") == Approx(1.0e-3).epsilon(1e-15));
  CHECK(*ParseFortranReal("1.0+3") == 1000.0);
  CHECK(*ParseFortranReal("-1.5-2") == Approx(-0.015).epsilon(1e-15));
  CHECK(*ParseFortranReal("7") == 7.0);
  CHECK(*ParseFortranReal("  2.5e1  ") == 25.0);
  CHECK_FALSE(ParseFortranReal("abc"));
  CHECK_FALSE(ParseFortranReal("1.0e"));
  CHECK_FALSE(ParseFortranReal("1.0x3"));
  CHECK_FALSE(ParseFortranReal("1 2"));
  CHECK_FALSE(ParseFortranReal("."));
  CHECK(*ParseFortranInt("12") == 12);
  CHECK(*ParseFortranInt("3.") == 3);
  CHECK(*ParseFortranInt("1.0e2") == 100);
  CHECK_FALSE(ParseFortranInt("1.5"));
}

TEST_CASE("Keyword blocks: comments, case, *END, blank lines, format suffixes", "[fe_io][lexer]") {
  const std::string text =
      "$ header comment\n"
      "*keyword\n"
      "*Title\n"
      "my deck\n"
      "*node\n"
      "$#   nid               x               y               z      tc      rc\n"
      "       1             0.0             1.5           2.0e3       0       0\n"
      "\n"
      "*NODE +\n"
      "                   2                 1.0                 2.0                 3.0\n"
      "*END\n"
      "*NODE\n"
      "this is after *END and never read\n";
  const Deck d = ReadDeckText(text, "deck.k");
  CHECK(d.title == "my deck");
  REQUIRE(d.blocks.size() == 2);
  CHECK(d.blocks[0].name == "NODE");
  CHECK(d.blocks[0].where.line == 5);
  REQUIRE(d.blocks[0].lines.size() == 2);  // the blank line is kept (it is a card of defaults)
  CHECK(d.blocks[0].lines[0].where.line == 7);
  CHECK_FALSE(d.blocks[0].long_format);
  CHECK(d.blocks[1].long_format);
  const Card c(d, d.blocks[0], &d.blocks[0].lines[0], "node card", kNodeLayout);
  CHECK(c.Int(0) == 1);
  CHECK(c.Real(2) == 1.5);
  CHECK(c.Real(3) == 2000.0);
  const Card l(d, d.blocks[1], &d.blocks[1].lines[0], "node card", kNodeLayout);
  CHECK(l.Int(0) == 2);
  CHECK(l.Real(1) == 1.0);
  CHECK(l.Real(3) == 3.0);
  CHECK(Has(l.FieldLabel(3), "columns 61-80"));
}

TEST_CASE("*KEYWORD LONG=Y makes every field 20 characters; '-' restores the standard format", "[fe_io][lexer]") {
  const Deck d = ReadDeckText(
      "*KEYWORD LONG=Y\n*NODE\n                   7                 1.0                 2.0                 3.0\n"
      "*NODE -\n       8             4.0\n",
      "long.k");
  REQUIRE(d.blocks.size() == 2);
  CHECK(d.blocks[0].long_format);
  CHECK_FALSE(d.blocks[1].long_format);
  const Card a(d, d.blocks[0], &d.blocks[0].lines[0], "node card", kNodeLayout);
  CHECK(a.Int(0) == 7);
  CHECK(a.Real(2) == 2.0);
  const Card b(d, d.blocks[1], &d.blocks[1].lines[0], "node card", kNodeLayout);
  CHECK(b.Int(0) == 8);
  CHECK(b.Real(1) == 4.0);
}

TEST_CASE("Free format: comma-separated fields, blanks between commas take defaults", "[fe_io][lexer]") {
  const Deck d = ReadDeckText("*NODE\n3, 1.0d0, , -2.5+1\n", "free.k");
  const Card c(d, d.blocks[0], &d.blocks[0].lines[0], "node card", kNodeLayout);
  CHECK(c.Int(0) == 3);
  CHECK(c.Real(1) == 1.0);
  CHECK(c.Blank(2));
  CHECK(c.Real(2, 9.0) == 9.0);
  CHECK(c.Real(3) == -25.0);
  CHECK(c.Int(4, 0) == 0);
  CHECK(Has(c.FieldLabel(3), "free-format field 4"));
  // too many fields is found when the card is read
  const Deck d2 = ReadDeckText("*NODE\n1,2,3,4,5,6,7\n", "f.k");
  const std::string m = ErrorOf([&] { Card(d2, d2.blocks[0], &d2.blocks[0].lines[0], "node card", kNodeLayout); });
  CHECK(Has(m, "f.k:2"));
  CHECK(Has(m, "too many comma-separated fields"));
  CHECK(Has(m, "given 7 fields; expected at most 6 fields"));
}

TEST_CASE("Card errors name file:line, keyword, card, field, columns, value and expectation", "[fe_io][lexer]") {
  const Deck d = ReadDeckText("*MAT_TEST\n         1      abc\n       1.5\n", "bad.k");
  const Card c(d, d.blocks[0], &d.blocks[0].lines[0], "card 1", kTen);
  const std::string m = ErrorOf([&] { (void)c.Real(1); });
  CHECK(m ==
        "bad.k:2: '*MAT_TEST card 1, field B (columns 11-20)': not a number (given 'abc'; expected a real number "
        "such as 1.5, -2., 1.0e3, 1.0d3 or 1.0+3)");
  const Card c2(d, d.blocks[0], &d.blocks[0].lines[1], "card 2", kTen);
  CHECK(Has(ErrorOf([&] { (void)c2.Int(0); }), "bad.k:3: '*MAT_TEST card 2, field A (columns 1-10)': not an integer (given '1.5'"));
  CHECK(Has(ErrorOf([&] { (void)c2.Real(1); }), "field B (columns 11-20)': missing value (given blank; expected a real number)"));
  CHECK(Has(ErrorOf([&] { (void)c.Id(2); }), "missing value"));
  const Deck z = ReadDeckText("*X\n         0\n", "z.k");
  const Card cz(z, z.blocks[0], &z.blocks[0].lines[0], "card 1", kTen);
  CHECK(Has(ErrorOf([&] { (void)cz.Id(0); }), "an id must be positive (given '0'; expected an integer > 0)"));
  // a missing card: every field blank, defaults apply, required fields say so at the keyword line
  const Card none(d, d.blocks[0], nullptr, "card 3", kTen);
  CHECK(none.Real(0, 4.0) == 4.0);
  CHECK(Has(ErrorOf([&] { (void)none.Real(0); }), "bad.k:1: '*MAT_TEST card 3, field A (columns 1-10)': missing value"));
}

TEST_CASE("Fixed columns: text past the last field, tabs", "[fe_io][lexer]") {
  const Deck d = ReadDeckText("*X\n         1         2         3         4       extra\n*Y\n1\t2\n", "cols.k");
  CHECK(ErrorOf([&] { Card(d, d.blocks[0], &d.blocks[0].lines[0], "card 1", kTen); }) ==
        "cols.k:2: '*X card 1': text after the last field (D, which ends at column 40) (given 'extra'; expected 4 "
        "fields in columns 1-40). Hint: check the column alignment, or separate the fields with commas");
  CHECK(Has(ErrorOf([&] { Card(d, d.blocks[1], &d.blocks[1].lines[0], "card 1", kTen); }),
            "cols.k:4: '*Y card 1': tab characters are not allowed in fixed-column cards"));
}

TEST_CASE("*PARAMETER: R, I and C types, &name and -&name references, errors", "[fe_io][lexer]") {
  const Deck d = ReadDeckText(
      "*KEYWORD\n"
      "*PARAMETER\n"
      "$#   prmr1      val1     prmr2      val2     prmr3      val3\n"
      "R    thick     2.5d0I    count         4C     name     steel\n"
      "*X\n"
      "    &thick   -&THICK    &count     &name\n",
      "par.k");
  REQUIRE(d.parameters.size() == 3);
  CHECK(d.parameters.at("THICK").number == 2.5);
  CHECK(d.parameters.at("COUNT").type == 'I');
  CHECK(d.parameters.at("NAME").text == "steel");
  const Card c(d, d.blocks[0], &d.blocks[0].lines[0], "card 1", kTen);
  CHECK(c.Real(0) == 2.5);
  CHECK(c.Real(1) == -2.5);
  CHECK(c.Int(2) == 4);
  CHECK(c.Text(3) == "steel");
  CHECK(Has(ErrorOf([&] { (void)c.Real(3); }), "parameter 'NAME' is of type C (character)"));

  const Deck u = ReadDeckText("*PARAMETER\nR       t1       1.0\n*X\n     &t2\n", "u.k");
  const Card cu(u, u.blocks[0], &u.blocks[0].lines[0], "card 1", kTen);
  CHECK(ErrorOf([&] { (void)cu.Real(0); }) ==
        "u.k:4: '*X card 1, field A (columns 1-10)': undefined parameter 'T2' (given '&t2'; expected one of T1). "
        "Hint: define it in *PARAMETER before use");
  CHECK(Has(ErrorOf([] { ReadDeckText("*PARAMETER\nQ       t1       1.0\n", "q.k"); }),
            "q.k:2: '*PARAMETER parameter card, field PRMR1 (columns 1-10)': a parameter name must start with its type"));
  CHECK(Has(ErrorOf([] { ReadDeckText("*PARAMETER\nR       t1       1.0\n*PARAMETER\nR       T1       2.0\n", "dup.k"); }),
            "dup.k:4: '*PARAMETER parameter card, field PRMR1 (columns 1-10)': parameter 'T1' is defined twice (first at dup.k:2)"));
  CHECK(Has(ErrorOf([] { ReadDeckText("*PARAMETER\nI       n1       1.5\n", "i.k"); }), "field VAL1 (columns 11-20)': not an integer"));
  CHECK(Has(ErrorOf([] { ReadDeckText("*PARAMETER_EXPRESSION\nR x 1+2\n", "e.k"); }),
            "e.k:1: '*PARAMETER_EXPRESSION': keyword not supported"));
}

TEST_CASE("*INCLUDE: paths relative to the including file, nested, missing and cyclic", "[fe_io][lexer]") {
  const auto dir = TempDir("include");
  Write(dir / "main.k", "*KEYWORD\n*PARAMETER\nR       tt       3.0\n*INCLUDE\nparts/mesh.k\n*X\n         9\n*END\n");
  Write(dir / "parts" / "mesh.k", "*NODE\n       1             0.0\n*INCLUDE\n../more.k\n*END\n*NODE\nignored after end\n");
  Write(dir / "more.k", "*NODE\n       2            &tt\n");
  const Deck d = ReadDeckFile((dir / "main.k").string());
  REQUIRE(d.blocks.size() == 3);
  CHECK(d.blocks[0].name == "NODE");
  CHECK(Has(d.blocks[0].where.origin, "mesh.k"));
  CHECK(d.blocks[1].name == "NODE");
  CHECK(Has(d.blocks[1].where.origin, "more.k"));
  CHECK(d.blocks[2].name == "X");  // *END in an included file ends only that file
  CHECK(d.files.size() == 3);
  const Card c(d, d.blocks[1], &d.blocks[1].lines[0], "node card", kNodeLayout);
  CHECK(c.Real(1) == 3.0);  // parameters of the main file are seen in included files

  Write(dir / "missing.k", "*KEYWORD\n*INCLUDE\nnot_there.k\n");
  const std::string m = ErrorOf([&] { ReadDeckFile((dir / "missing.k").string()); });
  CHECK(Has(m, "missing.k:3: '*INCLUDE': cannot open the included file"));
  CHECK(Has(m, "not_there.k"));
  Write(dir / "a.k", "*INCLUDE\nb.k\n");
  Write(dir / "b.k", "*INCLUDE\na.k\n");
  CHECK(Has(ErrorOf([&] { ReadDeckFile((dir / "a.k").string()); }), "the file includes itself"));
  CHECK(Has(ErrorOf([&] { ReadDeckFile((dir / "nope.k").string()); }), "cannot open the deck file"));
}

TEST_CASE("Lexer errors: data before a keyword, bad *KEYWORD options, I10 format", "[fe_io][lexer]") {
  CHECK(ErrorOf([] { ReadDeckText("1 2 3\n*NODE\n", "x.k"); }) ==
        "x.k:1: data line outside any keyword (given '1 2 3'; expected a keyword line (starting with '*') before the "
        "first data line)");
  CHECK(Has(ErrorOf([] { ReadDeckText("*KEYWORD LONG=Q\n", "k.k"); }), "k.k:1: '*KEYWORD': unknown *KEYWORD option (given 'LONG=Q'"));
  CHECK(Has(ErrorOf([] { ReadDeckText("*KEYWORD I10=Y\n", "k.k"); }), "the I10 format is not supported"));
  CHECK(Has(ErrorOf([] { ReadDeckText("*NODE %\n", "k.k"); }), "the I10 format ('%' suffix) is not supported"));
  const Deck ok = ReadDeckText("*KEYWORD 100000000 LONG=S\n*NODE\n", "k.k");
  CHECK(ok.blocks.size() == 1);
}
