#include "cli/admin_commands.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "cli/credential_options.h"
#include "client/memory_client.h"
#include "http/json_mapping.h"
#include "memory/instance.h"

namespace objmem::cli {
namespace {

// UtcText, or "-" for 0 (never).
std::string UtcMicros(int64_t unix_micros) {
  return unix_micros == 0 ? "-" : UtcText(unix_micros);
}

// The memory verbs' connection options but --robot: the token verbs speak
// with an admin's token, which names its robot, so their own --robot is
// the robot a token is for.
void AddAdminConnectionOptions(CLI::App& command, Connection& c) {
  AddConnectionOptions(command, c);
  command.remove_option(command.get_option("--robot"));
}

}  // namespace

void AddAdminCommands(CLI::App& app, std::function<int()>& run) {
  CLI::App* token = app.add_subcommand(
      "token", "Add, revoke or list the memory's tokens (an admin's --token)");
  token->require_subcommand(1);
  // token add --robot R --role ROLE
  {
    auto c = std::make_shared<Connection>();
    auto robot = std::make_shared<std::string>();
    auto role = std::make_shared<std::string>();
    auto days = std::make_shared<double>(0);
    auto limits = std::make_shared<client::TokenLimits>();
    CLI::App* cmd = token->add_subcommand(
        "add", "Make a token for a robot; prints its secret, shown this once");
    AddAdminConnectionOptions(*cmd, *c);
    cmd->add_option("--robot", *robot, "the robot the token speaks for")
        ->required();
    cmd->add_option("--role", *role, "reader, teacher or admin")->required();
    cmd->add_option("--expires-in-days", *days,
                    "refused this many days from now (0: never)")
        ->capture_default_str();
    cmd->add_option("--max-calls-in-flight", limits->max_calls_in_flight,
                    "the robot's calls in the server at once with this "
                    "token, in place of the server's --max-calls-in-flight "
                    "(0: no limit)");
    cmd->add_option("--max-calls-per-second", limits->max_calls_per_second,
                    "the robot's calls a second with this token, in place of "
                    "the server's --max-calls-per-second (0: no limit)");
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<v1::AddTokenResponse> added = client.AddToken(
            *robot, *role, static_cast<int64_t>(std::llround(*days * 86400)),
            *limits);
        if (!added.ok()) return Fail("token add", added.status());
        if (c->json) {
          nlohmann::json out = http::TokenToJson(added->info());
          out["token"] = added->token();
          std::cout << out.dump() << "\n";
        } else {
          std::cout << "token " << added->info().sha256_prefix()
                    << " for robot " << added->info().robot_id() << " ("
                    << added->info().role()
                    << "); its secret, shown this once:\n"
                    << added->token() << "\n";
        }
        return 0;
      };
    });
  }
  // token revoke --robot R
  {
    auto c = std::make_shared<Connection>();
    auto robot = std::make_shared<std::string>();
    CLI::App* cmd =
        token->add_subcommand("revoke", "Revoke every token of a robot");
    AddAdminConnectionOptions(*cmd, *c);
    cmd->add_option("--robot", *robot, "the robot")->required();
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<int64_t> revoked = client.RevokeToken(*robot);
        if (!revoked.ok()) return Fail("token revoke", revoked.status());
        if (c->json) {
          std::cout << nlohmann::json{{"robot_id", *robot},
                                      {"revoked_count", *revoked}}
                           .dump()
                    << "\n";
        } else {
          std::cout << "revoked " << *revoked << " token(s) of " << *robot
                    << "\n";
        }
        return 0;
      };
    });
  }
  // token list
  {
    auto c = std::make_shared<Connection>();
    CLI::App* cmd = token->add_subcommand(
        "list", "The memory's tokens: robot, role, created, last used");
    AddAdminConnectionOptions(*cmd, *c);
    cmd->callback([=, &run] {
      run = [=] {
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<v1::ListTokensResponse> tokens = client.ListTokens();
        if (!tokens.ok()) return Fail("token list", tokens.status());
        if (c->json) {
          std::cout << http::TokensToJson(*tokens).dump() << "\n";
          return 0;
        }
        std::printf("%-24s %-8s %-20s %-20s %-20s %-12s %-10s %s\n", "ROBOT",
                    "ROLE", "CREATED (UTC)", "LAST USED (UTC)", "EXPIRES (UTC)",
                    "IN FLIGHT", "PER SECOND", "SHA-256");
        // A limit the token does not set is the server's flag's; 0 is none,
        // as the console shows them.
        const auto limit = [](bool set, double value) {
          if (!set) return std::string("server's");
          return value == 0 ? std::string("no limit") : absl::StrCat(value);
        };
        for (const v1::TokenInfo& t : tokens->tokens()) {
          std::printf(
              "%-24s %-8s %-20s %-20s %-20s %-12s %-10s %s\n",
              t.robot_id().c_str(), t.role().c_str(),
              UtcMicros(t.created_unix_micros()).c_str(),
              UtcMicros(t.last_used_unix_micros()).c_str(),
              UtcMicros(t.expires_unix_micros()).c_str(),
              limit(t.has_max_calls_in_flight(), t.max_calls_in_flight())
                  .c_str(),
              limit(t.has_max_calls_per_second(), t.max_calls_per_second())
                  .c_str(),
              t.sha256_prefix().c_str());
        }
        return 0;
      };
    });
  }
  // audit [--robot R] [--since T] [--before ID] [--limit N]
  {
    auto c = std::make_shared<Connection>();
    auto robot = std::make_shared<std::string>();
    auto since = std::make_shared<std::string>();
    auto before = std::make_shared<int64_t>(0);
    auto limit = std::make_shared<int>(0);
    CLI::App* cmd = app.add_subcommand(
        "audit", "Who changed the memory and its tokens, newest first");
    AddAdminConnectionOptions(*cmd, *c);
    cmd->add_option("--robot", *robot, "only the changes this robot asked for");
    cmd->add_option("--since", *since,
                    "only those made at or after a UTC time "
                    "(2026-12-24T10:00:00Z) or within an age (90m, 24h, 7d)");
    cmd->add_option("--before", *before,
                    "only entries with an id below this one (to page back)");
    cmd->add_option("--limit", *limit,
                    "at most this many (0: 100, at most 1000)");
    cmd->callback([=, &run] {
      run = [=] {
        v1::ListAuditRequest request;
        request.set_robot_id(*robot);
        if (!since->empty()) {
          absl::StatusOr<int64_t> micros =
              http::ParseTimeOrAge("--since", *since, UnixMicros());
          if (!micros.ok()) return Fail("audit", micros.status());
          request.set_since_unix_micros(*micros);
        }
        request.set_before_id(*before);
        request.set_limit(*limit);
        client::MemoryClient client = Connect(*c);
        absl::StatusOr<v1::ListAuditResponse> audit = client.ListAudit(request);
        if (!audit.ok()) return Fail("audit", audit.status());
        if (c->json) {
          std::cout << http::AuditToJson(*audit).dump() << "\n";
          return 0;
        }
        std::printf("%-8s %-20s %-16s %-12s %-12s %-12s %-24s %-8s %s\n", "ID",
                    "TIME (UTC)", "ROBOT", "TOKEN", "REPLICA", "ACTION",
                    "TARGET", "COUNT", "VERSION");
        for (const v1::AuditEntry& e : audit->entries()) {
          std::string target = e.target();
          if (e.instance_id() != 0) {
            target += " #" + std::to_string(e.instance_id());
          }
          if (!e.role().empty()) target += " (" + e.role() + ")";
          std::printf(
              "%-8lld %-20s %-16s %-12s %-12s %-12s %-24s %-8lld %lld\n",
              static_cast<long long>(e.id()),
              UtcMicros(e.unix_micros()).c_str(), e.robot_id().c_str(),
              e.token_id().empty() ? "-" : e.token_id().c_str(),
              e.replica_id().empty() ? "-" : e.replica_id().c_str(),
              e.action().c_str(), target.c_str(),
              static_cast<long long>(e.count()),
              static_cast<long long>(e.memory_version()));
        }
        return 0;
      };
    });
  }
}

}  // namespace objmem::cli
