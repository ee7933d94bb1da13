// A shared library that is not a Counterpoise plugin: no API-version symbol.
extern "C" int some_unrelated_function() { return 42; }
