// The headset: whether an OpenXR runtime is there. Debian 12 ships the loader and no runtime, so
// here this always answers no, with the loader's reason, and the GUI uses the desktop window.
#include <openxr/openxr.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "avt/app/gui.h"

namespace avt::app {

bool OpenXrAvailable(std::string* why) {
  XrInstanceCreateInfo info{};
  info.type = XR_TYPE_INSTANCE_CREATE_INFO;
  std::snprintf(info.applicationInfo.applicationName, XR_MAX_APPLICATION_NAME_SIZE, "avteleop");
  info.applicationInfo.apiVersion = XR_CURRENT_API_VERSION;
  XrInstance instance = XR_NULL_HANDLE;
  // the loader prints its search to stderr, five lines when there is no runtime: we say it in one
  std::fflush(stderr);
  const int saved = dup(2), null = open("/dev/null", O_WRONLY);
  if (saved >= 0 && null >= 0) dup2(null, 2);
  const XrResult r = xrCreateInstance(&info, &instance);
  if (saved >= 0) {
    dup2(saved, 2);
    close(saved);
  }
  if (null >= 0) close(null);
  if (XR_FAILED(r)) {
    char text[160];
    std::snprintf(text, sizeof text, "%s (%d)",
                  r == XR_ERROR_RUNTIME_UNAVAILABLE ? "no OpenXR runtime installed (XR_ERROR_RUNTIME_UNAVAILABLE)"
                  : r == XR_ERROR_RUNTIME_FAILURE   ? "the OpenXR runtime failed to start (XR_ERROR_RUNTIME_FAILURE)"
                                                    : "xrCreateInstance failed",
                  static_cast<int>(r));
    *why = text;
    return false;
  }
  XrInstanceProperties props{};
  props.type = XR_TYPE_INSTANCE_PROPERTIES;
  xrGetInstanceProperties(instance, &props);
  xrDestroyInstance(instance);
  *why = std::string("an OpenXR runtime is present (") + props.runtimeName +
         "), but this build has no headset output yet (stereo rendering is not built)";
  return false;
}

}  // namespace avt::app
