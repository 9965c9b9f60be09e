#include "cli/review_commands.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "cli/credential_options.h"
#include "client/memory_client.h"
#include "http/json_mapping.h"
#include "memory/instance.h"

namespace objmem::cli {
namespace {

void PrintEntries(const v1::ListReviewResponse& review) {
  std::printf("%-8s %-20s %-16s %-16s %-10s %-20s %-20s %s\n", "ID",
              "TIME (UTC)", "ROBOT", "REASON", "USEFUL", "ANSWER", "RIVAL",
              "STATE");
  for (const v1::ReviewEntry& e : review.entries()) {
    std::string rival = "-";
    for (const v1::Neighbour& n : e.neighbours()) {
      if (n.label() != e.label()) {
        rival = n.label();
        break;
      }
    }
    std::string state = e.action();
    if (!e.answered_label().empty()) state += " as " + e.answered_label();
    if (!e.answered_robot_id().empty()) state += " by " + e.answered_robot_id();
    std::printf("%-8lld %-20s %-16s %-16s %-10.3f %-20s %-20s %s\n",
                static_cast<long long>(e.entry_id()),
                UtcText(e.unix_micros()).c_str(), e.robot_id().c_str(),
                e.reason().c_str(), e.usefulness(),
                e.label().empty() ? "(unknown)" : e.label().c_str(),
                rival.c_str(), state.c_str());
  }
}

// confirm, correct and skip: one command each, `with_label` for correct.
void AddAnswerCommand(CLI::App& review, std::function<int()>& run,
                      const std::string& name, v1::ReviewAction action,
                      const std::string& help, bool with_label) {
  auto c = std::make_shared<Connection>();
  auto id = std::make_shared<int64_t>(0);
  auto label = std::make_shared<std::string>();
  CLI::App* cmd = review.add_subcommand(name, help);
  AddConnectionOptions(*cmd, *c);
  cmd->add_option("id", *id, "the entry (review list's ID)")->required();
  if (with_label) {
    cmd->add_option("label", *label, "the true category")->required();
  }
  cmd->callback([=, &run] {
    run = [=] {
      client::MemoryClient client = Connect(*c);
      absl::StatusOr<v1::AnswerReviewResponse> answered =
          client.AnswerReview(*id, action, *label);
      if (!answered.ok()) {
        return Fail("review " + name, answered.status(),
                    "entry " + std::to_string(*id));
      }
      if (c->json) {
        std::cout << nlohmann::json{{"entry_id", *id},
                                    {"instance_id", answered->instance_id()},
                                    {"memory_version",
                                     answered->memory_version()}}
                         .dump()
                  << "\n";
      } else if (answered->instance_id() != 0) {
        std::cout << "entry " << *id << ": taught as instance "
                  << answered->instance_id() << "\n";
      } else {
        std::cout << "entry " << *id << ": skipped\n";
      }
      return 0;
    };
  });
}

}  // namespace

void AddReviewCommands(CLI::App& app, std::function<int()>& run) {
  CLI::App* review = app.add_subcommand(
      "review", "The fleet's least certain answers: list, show, answer");
  review->require_subcommand(1);
  // review list [--answered] [--limit N]
  {
    auto c = std::make_shared<Connection>();
    auto answered = std::make_shared<bool>(false);
    auto limit = std::make_shared<int>(0);
    CLI::App* cmd = review->add_subcommand(
        "list", "The pending entries, most useful first");
    AddConnectionOptions(*cmd, *c);
    cmd->add_flag("--answered", *answered,
                  "the answered entries instead, latest answer first");
    cmd->add_option("--limit", *limit,
                    "at most this many (0: 20, at most 100)");
    cmd->callback([=, &run] {
      run = [=] {
        v1::ListReviewRequest request;
        request.set_answered(*answered);
        request.set_limit(*limit);
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<v1::ListReviewResponse> listed =
            client.ListReview(request);
        if (!listed.ok()) return Fail("review list", listed.status());
        if (c->json) {
          std::cout << http::ReviewToJson(*listed).dump() << "\n";
        } else {
          PrintEntries(*listed);
        }
        return 0;
      };
    });
  }
  // review show ID
  {
    auto c = std::make_shared<Connection>();
    auto id = std::make_shared<int64_t>(0);
    CLI::App* cmd = review->add_subcommand(
        "show", "One entry with its neighbours (--json: and its cloud)");
    AddConnectionOptions(*cmd, *c);
    cmd->add_option("id", *id, "the entry (review list's ID)")->required();
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<v1::ReviewEntry> entry = client.GetReviewEntry(*id);
        if (!entry.ok()) {
          return Fail("review show", entry.status(),
                      "entry " + std::to_string(*id));
        }
        if (c->json) {
          std::cout << http::ReviewEntryToJson(*entry).dump() << "\n";
          return 0;
        }
        v1::ListReviewResponse one;
        *one.add_entries() = *entry;
        PrintEntries(one);
        std::printf("\n%-10s %-24s %s\n", "INSTANCE", "LABEL", "DISTANCE");
        for (const v1::Neighbour& n : entry->neighbours()) {
          std::printf("%-10lld %-24s %.4f\n",
                      static_cast<long long>(n.instance_id()),
                      n.label().c_str(), n.distance());
        }
        return 0;
      };
    });
  }
  AddAnswerCommand(*review, run, "confirm", v1::REVIEW_ACTION_CONFIRM,
                   "The answer was right: teach its view under it", false);
  AddAnswerCommand(*review, run, "correct", v1::REVIEW_ACTION_CORRECT,
                   "The answer was wrong: teach its view under LABEL", true);
  AddAnswerCommand(*review, run, "skip", v1::REVIEW_ACTION_SKIP,
                   "Leave it unanswered: nothing is taught", false);
}

}  // namespace objmem::cli
