// subject-split: the paper's protocol, a seeded random partition of subjects into a
// training and a test set.
#include "cli/tool.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/output.hpp"
#include "model/dataset.hpp"
#include "model/evaluate.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  CLI::App app{
      "Split the subjects of samples files at random (seeded) into a training and a test set,\n"
      "written as two subject lists (one id per line) for hmm-fit --subjects and arousal-eval\n"
      "--subjects. The paper: 38 training and 18 test subjects of 56.",
      "subject-split"};
  std::vector<std::string> inputs;
  std::string train = "train.txt", test = "test.txt";
  std::size_t test_count = 18;
  std::uint64_t seed = 1;
  app.add_option("samples", inputs, "Samples CSV files, or - for stdin")
      ->required()
      ->type_name("FILE");
  app.add_option("--test-count", test_count, "Subjects in the test set, 1 to 1000000")
      ->type_name("N")
      ->check(cli::integer(1, 1000000))
      ->capture_default_str();
  app.add_option("--seed", seed,
                 "Seed of the partition, 0 to 2^63 - 1 (the same seed and subjects give the same "
                 "split)")
      ->type_name("N")
      ->check(cli::seed())
      ->capture_default_str();
  app.add_option("--train", train, "Where to write the training list")
      ->type_name("FILE")
      ->capture_default_str();
  app.add_option("--test", test, "Where to write the test list")
      ->type_name("FILE")
      ->capture_default_str();
  cli::add_common_options(app,
                          "Example: subject-split samples.csv --test-count 18 --seed 1 --train "
                          "train.txt --test test.txt");
  return cli::run_tool(app, argc, argv, [&] {
    cli::check_files(cli::named_files("samples", inputs), {{"--train", train}, {"--test", test}});
    const model::Dataset data = model::read_samples(inputs);
    const model::SubjectSplit split = model::split_subjects(data.subjects, test_count, seed);
    io::OutputSet lists;
    lists.add_text(train, model::subject_list_text(split.train));
    lists.add_text(test, model::subject_list_text(split.test));
    lists.commit();
    io::info(std::to_string(split.train.size()) + " training and " +
             io::count_of(split.test.size(), "test subject"));
  });
}
