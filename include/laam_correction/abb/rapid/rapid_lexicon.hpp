// The RAPID lexicon: reserved words, case folding, the language's limits and the constants and
// number formatting that the writer, the interpreter and the program validator share. ROS-free.
//
// One home so that what the writer emits and what the interpreter accepts cannot drift apart.
#pragma once

#include <cstddef>
#include <string>

#include "laam_correction/geometry/geometry_types.hpp"  // kPi, kDeg

namespace laam {
namespace rapid {

/// Longest RAPID identifier, characters.
constexpr std::size_t kMaxIdentifierLength = 32;
/// Longest RAPID string value, characters.
constexpr std::size_t kMaxStringLength = 80;

/// pi and one degree in radians (RAPID angles are in degrees; the API is in radians).
using laam::kDeg;
using laam::kPi;

/// How the writer marks an unused external axis in extjoint.
constexpr const char* kUnusedAxisText = "9E+09";
/// An extjoint value at or beyond this magnitude is an unused axis (RAPID writes 9E+09).
constexpr double kUnusedAxisThreshold = 8.9e9;

/// Moves and gaps shorter than this (m) are dropped / joined by the writer; the validator agrees.
constexpr double kMinMoveLength = 1e-6;

/// speeddata besides v_tcp, as in the predefined v-data: v_ori deg/s.
constexpr double kSpeedOrientation = 500.0;
/// speeddata v_leax, mm/s (predefined v-data).
constexpr double kSpeedLinearExternal = 5000.0;
/// speeddata v_reax, deg/s (predefined v-data).
constexpr double kSpeedRotationalExternal = 1000.0;

/// triggdata names of the print program's laser switching (writer emits, validator checks).
constexpr const char* kLaserOnTrigger = "trLaserOn";
/// triggdata name that switches the laser off at the end of a track.
constexpr const char* kLaserOffTrigger = "trLaserOff";

/// ASCII upper case ('a'..'z' only; RAPID text is ASCII and names are case-insensitive).
std::string upper(std::string s);
/// ASCII lower case ('A'..'Z' only).
std::string lower(std::string s);
/// True if `word` is a RAPID reserved word, in any letter case.
bool isReservedWord(const std::string& word);

}  // namespace rapid

/// RAPID identifier: 1..32 characters, a letter first, then letters, digits or '_', not a
/// reserved word.
bool isValidRapidIdentifier(const std::string& name);
/// Fixed-point decimal text, '.' separator, no exponent, independent of the C/C++ locale,
/// rounded half away from zero; never "-0.000". Throws std::invalid_argument if not finite.
std::string formatRapidFixed(double value, int decimals);
/// Metres -> millimetres text with 3 decimals (rounded to the nearest micrometre): 0.0125 -> "12.500".
std::string formatRapidMillimetres(double metres);

}  // namespace laam
