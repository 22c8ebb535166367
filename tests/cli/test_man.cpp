// The man page documents every option that --help prints, for every subcommand.
#include <gtest/gtest.h>

#include <regex>
#include <algorithm>
#include <set>
#include <sstream>

#include "cli_harness.h"

namespace {

std::set<std::string> optionsIn(const std::string& help) {
  std::set<std::string> names;
  const std::regex re("(^|[ ,])(--[a-z][a-z0-9-]*)");
  for (auto it = std::sregex_iterator(help.begin(), help.end(), re); it != std::sregex_iterator(); ++it)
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
    const std::string section = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const auto help = testing_cli::run(sub + " --help");
    ASSERT_EQ(help.status, 0) << sub;
    for (const auto& opt : optionsIn(help.out))
      EXPECT_NE(section.find(opt), std::string::npos) << sub << " " << opt << " is not in its section of man/mdfbake.1";
  }
}

}  // namespace
