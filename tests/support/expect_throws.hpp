#pragma once
// EXPECT_THROWS_MESSAGE(statement, Exception, substring): the statement throws Exception (or a
// subclass) whose what() contains the substring (after Drake's macro of the same name).

#include <gtest/gtest.h>

#include <string>

#define EXPECT_THROWS_MESSAGE(statement, exception, substring)             \
  do {                                                                     \
    try {                                                                  \
      static_cast<void>(statement);                                        \
      ADD_FAILURE() << "expected " #exception " from: " #statement;        \
    } catch (const exception& e) {                                         \
      EXPECT_NE(std::string(e.what()).find(substring), std::string::npos)  \
          << "message '" << e.what() << "' lacks '" << (substring) << "'"; \
    }                                                                      \
  } while (false)
