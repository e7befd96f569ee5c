"""Explanations of verdicts, written by the people who ran a validation (`--notes FILE`): a
Markdown file of sections `## <check key>`, each the explanation printed under that check (a FAIL
must say whether it is a model difference, too little strain or a bug). Text before the first
section is ignored."""
import pathlib


class NotesError(Exception):
    """A notes file that cannot be read or names no known check; exit status 2."""


def read_notes(path, keys):
    """{check key: explanation} from the file at `path`; `keys` are the checks that exist."""
    try:
        text = pathlib.Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise NotesError(f"--notes {path}: cannot read it: {e.strerror or e}") from e
    except UnicodeDecodeError as e:
        raise NotesError(f"--notes {path}: not UTF-8 text ({e.reason} at byte {e.start})") from e
    notes, key, body = {}, None, []

    def close():
        if key is not None:
            explanation = "\n".join(body).strip()
            if not explanation:
                raise NotesError(f"--notes {path}: section '{key}' is empty")
            notes[key] = explanation

    for number, line in enumerate(text.splitlines(), 1):
        if line.startswith("## "):
            close()
            key, body = line[3:].strip(), []
            if key not in keys:
                raise NotesError(f"--notes {path}, line {number}: '{key}' is not a check; the checks are "
                                 + ", ".join(keys))
            if key in notes:
                raise NotesError(f"--notes {path}, line {number}: a second section '{key}'")
        elif key is not None:
            body.append(line)
    close()
    return notes


def explanation_lines(text):
    """The explanation as a list item of the check: its paragraphs indented under the item."""
    lines = text.splitlines()
    return [f"- **Explanation:** {lines[0]}"] + [f"  {line}" if line.strip() else "" for line in lines[1:]]
