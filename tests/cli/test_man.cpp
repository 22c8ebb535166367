// The man page documents every option that --help prints, and no other, for every
// subcommand.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

#include "cli_harness.h"

namespace {

std::set<std::string> optionsIn(const std::string& help) {
  std::set<std::string> names;
  const std::regex re("(^|[ ,])(--[a-z][a-z0-9-]*)");
  for (auto it = std::sregex_iterator(help.begin(), help.end(), re); it != std::sregex_iterator();
       ++it)
    names.insert((*it)[2]);
  return names;
}

std::vector<std::string> subcommands(const std::string& help) {
  std::vector<std::string> subs;
  const auto at = help.find("Subcommands:");
  std::istringstream in(help.substr(at == std::string::npos ? help.size() : at));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string name;
    if (line.rfind("  ", 0) == 0 && (w >> name)) subs.push_back(name);
  }
  return subs;
}

// The options a man page section documents as its own: those of its .TP items (the
// option lines, ".B --x", ".BI --x ...", ".BR -h \", \" --help ..."); the text around
// them may name options of other subcommands and tools.
std::set<std::string> documentedOptions(const std::string& section) {
  std::set<std::string> names;
  std::istringstream in(section);
  std::string line;
  bool item = false;
  while (std::getline(in, line)) {
    if (line.rfind(".TP", 0) == 0) {
      item = true;
      continue;
    }
    if (item && (line.rfind(".B", 0) == 0 || line.rfind(".I", 0) == 0)) {
      const std::regex re("(^|[ \"])(--[a-z][a-z0-9-]*)");
      for (auto it = std::sregex_iterator(line.begin(), line.end(), re);
           it != std::sregex_iterator(); ++it)
        names.insert((*it)[2]);
    }
    item = false;
  }
  return names;
}

TEST(ManPage, NamesEverySubcommandAndOption) {
  const std::string man = testing_cli::readFile(std::string(MDF_SOURCE_DIR) + "/man/mdfbake.1");
  ASSERT_FALSE(man.empty());
  // roff escapes hyphens as \-: compare against the unescaped text.
  const std::string text = std::regex_replace(man, std::regex(R"(\\-)"), "-");
  const auto top = testing_cli::run("--help");
  ASSERT_EQ(top.status, 0);
  const auto subs = subcommands(top.out);
  ASSERT_GE(subs.size(), 2u) << top.out;
  for (const auto& sub : subs) {
    const auto start = text.find(".SS " + sub);
    ASSERT_NE(start, std::string::npos) << "no section for " << sub;
    const auto end = std::min(text.find(".SS ", start + 4), text.find(".SH ", start + 4));
    const std::string section =
        text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const auto help = testing_cli::run(sub + " --help");
    ASSERT_EQ(help.status, 0) << sub;
    const std::set<std::string> helpOptions = optionsIn(help.out);
    for (const auto& opt : helpOptions)
      EXPECT_NE(section.find(opt), std::string::npos)
          << sub << " " << opt << " is not in its section of man/mdfbake.1";
    // The other way round: every option the section documents is one --help names (a
    // renamed option left in the page would be documented, and refused).
    for (const auto& opt : documentedOptions(section))
      EXPECT_TRUE(helpOptions.count(opt))
          << sub << " " << opt << " is documented in man/mdfbake.1 but not in --help";
  }
}

// A message that sends the reader to "man mdfbake, SECTION" names a section the page has.
TEST(ManPage, EverySectionAMessageNamesExists) {
  const std::string man = testing_cli::readFile(std::string(MDF_SOURCE_DIR) + "/man/mdfbake.1");
  int references = 0;
  for (const char* dir : {"cli", "libbake/src", "libscene/src", "libfiles/src", "libgeom/src",
                          "libreference/src", "adapters"}) {
    for (const auto& e :
         std::filesystem::recursive_directory_iterator(std::string(MDF_SOURCE_DIR) + "/" + dir)) {
      if (e.path().extension() != ".cpp" && e.path().extension() != ".h") continue;
      // Adjacent string literals joined, as the compiler joins them.
      const std::string code =
          std::regex_replace(testing_cli::readFile(e.path()), std::regex("\"\\s*\""), "");
      const std::regex ref("man mdfbake, ([A-Z][A-Z ]*[A-Z])");
      for (auto it = std::sregex_iterator(code.begin(), code.end(), ref);
           it != std::sregex_iterator(); ++it, ++references)
        EXPECT_NE(man.find(".SH " + (*it)[1].str() + "\n"), std::string::npos)
            << e.path() << " names the section " << (*it)[1] << ", which man/mdfbake.1 lacks";
    }
  }
  EXPECT_GT(references, 0);
}

}  // namespace
