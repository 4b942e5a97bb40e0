// Writes the field listings of docs/checkpoint-format.md from the field lists
// that read and write blobs (Checkpoint::describe), or checks that the
// document holds exactly what they print.
//   checkpoint_format                 prints the listing of every version
//   checkpoint_format --check DOC     exit 1 if DOC's listings differ
//   checkpoint_format --update DOC    rewrites DOC's listings in place
// A listing sits between the lines "<!-- listing: version N -->" and
// "<!-- end of listing -->"; the prose around it is the document's own.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "core/checkpoint.hpp"

using libnpgpe::Checkpoint;

namespace {

const std::string end_marker = "<!-- end of listing -->";

std::string marker(std::uint32_t v) { return "<!-- listing: version " + std::to_string(v) + " -->"; }

// The document with every listing replaced by what the code prints; false
// (and a message) if a listing's markers are missing or the code fails.
bool regenerate(const std::string &doc, std::string &out)
{
    out = doc;
    for (std::uint32_t v = 1; v <= Checkpoint::format_version; ++v) {
        libnpgpe::Error err;
        const std::string listing = Checkpoint::describe(v, err);
        if (listing.empty()) {
            std::cerr << "checkpoint_format: " << err.text() << "\n";
            return false;
        }
        const std::size_t begin = out.find(marker(v) + "\n");
        const std::size_t end = begin == std::string::npos ? begin : out.find(end_marker, begin);
        if (end == std::string::npos) {
            std::cerr << "checkpoint_format: no listing of version " << v << " in the document\n";
            return false;
        }
        const std::size_t from = begin + marker(v).size() + 1;
        out.replace(from, end - from, "```text\n" + listing + "```\n");
    }
    return true;
}

} // namespace

int main(int argc, char **argv)
{
    if (argc == 1) {
        for (std::uint32_t v = 1; v <= Checkpoint::format_version; ++v) {
            libnpgpe::Error err;
            const std::string listing = Checkpoint::describe(v, err);
            if (listing.empty()) {
                std::cerr << "checkpoint_format: " << err.text() << "\n";
                return 1;
            }
            std::cout << marker(v) << "\n```text\n" << listing << "```\n" << end_marker << "\n";
        }
        return 0;
    }
    if (argc != 3 || (std::strcmp(argv[1], "--check") != 0 && std::strcmp(argv[1], "--update") != 0)) {
        std::cerr << "usage: checkpoint_format [--check DOC | --update DOC]\n";
        return 2;
    }
    std::ifstream in(argv[2], std::ios::binary);
    if (!in) {
        std::cerr << "checkpoint_format: cannot read " << argv[2] << "\n";
        return 2;
    }
    std::stringstream text;
    text << in.rdbuf();
    std::string fresh;
    if (!regenerate(text.str(), fresh))
        return 1;
    if (std::strcmp(argv[1], "--update") == 0) {
        std::ofstream(argv[2], std::ios::binary) << fresh;
        return 0;
    }
    if (fresh != text.str()) {
        std::cerr << "checkpoint_format: " << argv[2] << " differs from the format the code reads "
                  << "and writes; rerun checkpoint_format --update " << argv[2] << "\n";
        return 1;
    }
    return 0;
}
