"""What changed between two parts, for people: the change list (:mod:`.changes`), its text form
for terminals, git and CI (:mod:`.text`), and the other report formats built on it."""
