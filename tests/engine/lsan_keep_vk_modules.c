/* LeakSanitizer helper for the engine tests (issue 17), preloaded with
 * LD_PRELOAD in run.sh's ASan stage, never linked into a program.
 *
 * The Vulkan loader dlclose()s the driver (Mesa lavapipe) and the validation
 * layer when an instance is destroyed. LSan checks for leaks at exit, after
 * that, so whatever those modules left behind is reported from
 * "<unknown module>" and no suppression can name it. This dlclose() keeps
 * exactly those two kinds of module mapped (libvulkan_*.so drivers,
 * libVkLayer_*.so layers) and passes every other handle to the real one, so
 * tests/engine/lsan.supp can key its suppressions on the module names, and a
 * leak of ours, with no driver or layer frame on its stack, is still reported. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <link.h>
#include <string.h>

static int is_vulkan_module(void* handle) {
  struct link_map* map = NULL;
  if (dlinfo(handle, RTLD_DI_LINKMAP, &map) != 0 || map == NULL || map->l_name == NULL) return 0;
  const char* slash = strrchr(map->l_name, '/');
  const char* base = slash ? slash + 1 : map->l_name;
  return strncmp(base, "libvulkan_", 10) == 0 || strncmp(base, "libVkLayer_", 11) == 0;
}

int dlclose(void* handle) {
  static int (*real_dlclose)(void*) = NULL;
  if (real_dlclose == NULL) real_dlclose = (int (*)(void*))dlsym(RTLD_NEXT, "dlclose");
  if (handle != NULL && is_vulkan_module(handle)) return 0;
  return real_dlclose(handle);
}
