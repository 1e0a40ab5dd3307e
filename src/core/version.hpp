#pragma once
// The version, from CMake's project(VERSION): the one place it is written.
namespace dragdem {
inline constexpr const char* kVersion = DRAGDEM_VERSION;
}  // namespace dragdem
