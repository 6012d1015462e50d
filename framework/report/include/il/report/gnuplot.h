// The one gnuplot driver of the framework (run reports, report plugins and the sweep report): how
// to find the executable, the one quoting rule for script strings, and a figure written as
// NAME.dat + NAME.gp (PNG and SVG from the same plot commands) and drawn by running gnuplot in a
// child process (fork/exec, no shell), so any file or folder name works.
#pragma once
#include <filesystem>
#include <string>

namespace il::gnuplot {

// A gnuplot string in single quotes, where nothing is special but the quote itself ('' inside).
// Use it for every string in a script: file names, titles, labels.
std::string quote(const std::string& s);
// A title or label for an `enhanced` terminal, where _ ^ @ & ~ { } are markup (a stage named
// train_expert would print a subscript): those are escaped, then the text is quoted.
std::string text(const std::string& s);
// A string column of a data file (e.g. an xtic label): in double quotes, where gnuplot's data
// reader takes no escapes, so a double quote inside becomes a single one.
std::string data_string(const std::string& s);
// A number for a data file or a script: %.10g, NaN for what is not finite.
std::string number(double v);

// The executable: `requested`, else $IL_GNUPLOT, else `gnuplot`; a name without '/' is looked up
// on PATH. Returns "" when it is not an executable file.
std::string find(const std::string& requested = "");
// What to say when find() returned "": names what was looked for and how to install gnuplot.
std::string not_found_message(const std::string& requested = "");

struct Figure {
  std::string name;   // files NAME.dat, NAME.gp, NAME.png, NAME.svg in the folder
  std::string title;  // the script's first comment line
  int width = 800, height = 500;
  bool enhanced = true;  // `enhanced` text on the terminals (titles through text()), else `noenhanced`
  std::string data;      // written to NAME.dat ("" : no data file)
  std::string body;      // plot commands, run once for the PNG and once (after `reset`) for the SVG
};
// Writes NAME.dat (when there is data) and NAME.gp into `dir`.
void write_script(const std::filesystem::path& dir, const Figure& figure);
// write_script(), then runs `exe NAME.gp` in `dir` (output in NAME.log, kept only when not empty).
// Returns "" when NAME.png and NAME.svg were drawn, else the error text.
std::string draw(const std::string& exe, const std::filesystem::path& dir, const Figure& figure);
// Runs `exe NAME.gp` in `dir` (an existing script); same result as draw().
std::string run(const std::string& exe, const std::filesystem::path& dir, const std::string& name);

}  // namespace il::gnuplot
