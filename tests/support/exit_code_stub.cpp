// apps/main.cpp defines trench::apps::exit_code() for the command; tests that link the subcommands
// without main.cpp get it from here.
namespace trench::apps {
int& exit_code() {
  static int code = 0;
  return code;
}
}  // namespace trench::apps
