// auraplug/sound/interpret.hpp -- what an utterance means, the same for recognised speech and
// typed text (REST API, stdin): the vocabulary and the JSGF grammar come from the task.
//
// Names. An id's underscores are spoken as spaces ("resin_bottle" = "resin bottle"); a
// single word of an id also names it when no other name of its kind has that word
// ("resin", "hardener", "storage"). With a dictionary, a name with an unknown word is left out.
//
// Commands: "<verb> [me] the <item>", verbs bring, fetch, get, hand; the items are the
// objects a `transport` skill moves away from their initial location, each mapped to that
// skill ("bring me the roller" -> move_roller_to_workplace, item roller).
//
// Answers (to the robot's questions): "[the] <object>", "yes", "no": in the grammar, so they
// are recognised; they have no meaning of their own (the engine routes them, docs/voice.md).
//
// Context statements: "the <object> is [already|now|still|back] (on|at|in) the <place>" and
// "i put the <object> (on|at|in) the <place>", for every scene object and every region or
// agent of the scene ("the hardener bottle is already on the workplace" -> hardener_bottle
// at workplace), i.e. a value objects.<id>.location accepts.
//
// interpret() reads text leniently: case and punctuation are ignored ("roller's" reads as
// "roller is"), "please"
// and "can/could/would/will you" around it are dropped, and "the" is optional. Never throws.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aura/task/task.hpp"

namespace aura::sound {

struct Command {
  std::string phrase;  // "roller"
  std::string object;  // "roller"
  std::string skill;   // "move_roller_to_workplace"
};

struct Name {
  std::string phrase;  // "storage area" or "storage"
  std::string id;      // "storage_area"
};

struct Grammar {
  std::string jsgf;
  std::vector<Command> commands;  // one per phrase (an object may have several)
  std::vector<Name> objects;      // subjects of context statements
  std::vector<Name> places;       // regions and agents
};

// `dictionary` = the words the recognizer knows (empty = do not filter).
Grammar make_grammar(const task::Task& task, const std::vector<std::string>& dictionary);

struct Context {
  std::string object;    // "hardener_bottle"
  std::string location;  // "workplace"
};

struct Meaning {
  std::optional<Command> command;
  std::optional<Context> context;
};

Meaning interpret(const Grammar& grammar, std::string_view text);

}  // namespace aura::sound
