// A shared object named like a plugin but exporting no entry point.
extern "C" __attribute__((visibility("default"))) int torsim_not_a_plugin() {
  return 42;
}
