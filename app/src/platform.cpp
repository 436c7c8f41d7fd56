#include "avt/app/platform.h"

namespace avt::app {

const char* KeyName(Key key) {
  static const char* const names[static_cast<int>(Key::kCount)] = {
      "w", "s", "a", "d", "r", "f", "space", "plus", "minus", "1", "2", "3", "v", "escape", "backspace", "c"};
  return names[static_cast<int>(key)];
}

bool KeyFromName(const std::string& name, Key* key) {
  for (int k = 0; k < static_cast<int>(Key::kCount); ++k) {
    if (name == KeyName(static_cast<Key>(k))) {
      *key = static_cast<Key>(k);
      return true;
    }
  }
  return false;
}

}  // namespace avt::app
