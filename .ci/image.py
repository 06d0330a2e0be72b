"""What the CI image path (.ci/image.sh) needs to know, read from where it is written down.

  steps DOCKERFILE      the Dockerfile's instructions as tab-separated lines, for .ci/image.sh:
                        workdir PATH / run SHELL-COMMAND / env KEY=VALUE / cmd SHELL-QUOTED-WORDS
                        (refuses any instruction the CI path does not carry out, so the
                        Dockerfile cannot run something CI skips)
  context REPO          the files `COPY . .` puts into the image: what git has (tracked and
                        untracked-but-not-ignored, as in a fresh clone) minus .dockerignore,
                        NUL-separated for tar
  mirror SUITE          the Debian mirror this machine's apt uses for SUITE
  sources SUITE         one-line apt sources for SUITE and SUITE-* (updates, security) as this
                        machine's apt has them, for the root file system

Standard library only: runs under any python3 on the host and in the image.
"""
import glob
import json
import os
import re
import shlex
import subprocess
import sys

# Instructions the CI path carries out, and how (see .ci/image.sh).  Anything else is refused.
BASE = "debian:bookworm"   # .ci/image.sh makes this with debootstrap
HANDLED = ("FROM", "WORKDIR", "COPY", "RUN", "ENV", "CMD")


class DockerfileError(ValueError):
    pass


def instructions(text):
    """(INSTRUCTION, arguments) in order; comments dropped, backslash-newline continuations joined."""
    out, pending = [], ""
    for raw in text.splitlines():
        line = raw.strip()
        if not pending and (not line or line.startswith("#")):
            continue
        if pending and line.startswith("#"):   # comment lines inside a continuation are dropped
            continue
        if line.endswith("\\"):
            pending += line[:-1].rstrip() + " "
            continue
        line = (pending + line).strip()
        pending = ""
        word, _, args = line.partition(" ")
        out.append((word.upper(), args.strip()))
    if pending:
        raise DockerfileError("Dockerfile ends inside a continued line")
    return out


def _env_pairs(args):
    words = shlex.split(args)
    if words and "=" not in words[0]:          # legacy form: ENV KEY VALUE...
        return [(words[0], args.split(None, 1)[1] if len(words) > 1 else "")]
    pairs = []
    for word in words:
        key, sep, value = word.partition("=")
        if not sep or not key:
            raise DockerfileError(f"ENV {args!r}: expected KEY=VALUE")
        pairs.append((key, value))
    return pairs


def steps(text):
    """The Dockerfile as steps the CI path runs: [("workdir", path), ("run", cmd), ("env", "K=V"), ("cmd", [words])]."""
    out, workdir, copied, seen_from = [], None, False, False
    for word, args in instructions(text):
        if word not in HANDLED:
            raise DockerfileError(f"{word} {args}: the CI path (.ci/image.sh) does not carry out {word}; "
                                  "teach it, or do this in docker/install.sh")
        if args.startswith("<<") or (word == "RUN" and args.startswith("--")):
            raise DockerfileError(f"{word} {args}: heredocs and RUN flags are not carried out by the CI path")
        if word == "FROM":
            if seen_from or args != BASE:
                raise DockerfileError(f"FROM {args}: the CI path builds one stage from {BASE} only")
            seen_from = True
        elif word == "WORKDIR":
            if workdir is not None or copied or not args.startswith("/"):
                raise DockerfileError(f"WORKDIR {args}: the CI path needs one absolute WORKDIR before COPY")
            workdir = args
            out.append(("workdir", args))
        elif word == "COPY":
            if args != ". ." or workdir is None or copied:
                raise DockerfileError(f"COPY {args}: the CI path copies the checkout once, `COPY . .` after WORKDIR")
            copied = True
        elif word == "RUN":
            if not copied:
                raise DockerfileError(f"RUN {args}: the CI path runs steps after COPY only")
            if args.startswith("["):
                raise DockerfileError(f"RUN {args}: use the shell form (the CI path runs /bin/sh -c)")
            out.append(("run", args))
        elif word == "ENV":
            out.extend(("env", f"{k}={v}") for k, v in _env_pairs(args))
        elif word == "CMD":
            try:
                cmd = json.loads(args)
            except json.JSONDecodeError:
                cmd = None
            if not (isinstance(cmd, list) and cmd and all(isinstance(w, str) for w in cmd)):
                raise DockerfileError(f"CMD {args}: the CI path needs the exec form, CMD [\"word\", ...]")
            out = [s for s in out if s[0] != "cmd"] + [("cmd", cmd)]
    if not (seen_from and copied) or not any(s[0] == "cmd" for s in out):
        raise DockerfileError("Dockerfile needs FROM, WORKDIR, COPY . . and CMD")
    return out


def _dockerignore_regex(pattern):
    pattern = pattern.strip().lstrip("/")
    while pattern.endswith("/"):
        pattern = pattern[:-1]
    rx, i = "", 0
    while i < len(pattern):
        if pattern.startswith("**/", i):
            rx, i = rx + "(?:.*/)?", i + 3
        elif pattern.startswith("**", i):
            rx, i = rx + ".*", i + 2
        elif pattern[i] == "*":
            rx, i = rx + "[^/]*", i + 1
        elif pattern[i] == "?":
            rx, i = rx + "[^/]", i + 1
        else:
            rx, i = rx + re.escape(pattern[i]), i + 1
    return re.compile(rx + r"(?:/.*)?\Z")   # a pattern also excludes everything below a match


def dockerignored(paths, ignore_text):
    """The paths .dockerignore leaves out (last matching pattern wins, ! re-includes)."""
    rules = []
    for line in ignore_text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            keep = line.startswith("!")
            rules.append((keep, _dockerignore_regex(line[1:] if keep else line)))
    out = set()
    for path in paths:
        excluded = False
        for keep, rx in rules:
            if rx.match(path):
                excluded = not keep
        if excluded:
            out.add(path)
    return out


def context(repo):
    """Files of the checkout that `COPY . .` copies (git's view of a fresh clone, minus .dockerignore)."""
    listed = subprocess.run(["git", "-C", repo, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                            check=True, capture_output=True).stdout.decode().split("\0")
    paths = sorted({p for p in listed if p and os.path.lexists(os.path.join(repo, p))})
    ignore = os.path.join(repo, ".dockerignore")
    dropped = dockerignored(paths, open(ignore).read()) if os.path.exists(ignore) else set()
    return [p for p in paths if p not in dropped]


def apt_entries(etc="/etc/apt"):
    """(uri, suite, components) of every enabled `deb` source in this machine's apt configuration."""
    entries = []
    one_line = [os.path.join(etc, "sources.list")] + sorted(glob.glob(os.path.join(etc, "sources.list.d", "*.list")))
    for path in one_line:
        if not os.path.exists(path):
            continue
        for line in open(path):
            words = line.split("#", 1)[0].split()
            if not words or words[0] != "deb":
                continue
            words = words[1:]
            if words and words[0].startswith("["):          # [options]
                while words and not words[0].endswith("]"):
                    words.pop(0)
                words = words[1:]
            if len(words) >= 2:
                entries.append((words[0], words[1], words[2:]))
    for path in sorted(glob.glob(os.path.join(etc, "sources.list.d", "*.sources"))):
        for stanza in re.split(r"\n\s*\n", open(path).read()):
            fields, key = {}, None
            for line in stanza.splitlines():
                if line.startswith("#") or not line.strip():
                    continue
                if line[0] in " \t" and key:
                    fields[key] += " " + line.strip()
                    continue
                key, _, value = line.partition(":")
                key = key.strip().lower()
                fields[key] = value.strip()
            if "deb" not in fields.get("types", "").split() or fields.get("enabled", "yes").lower() == "no":
                continue
            for uri in fields.get("uris", "").split():
                for suite in fields.get("suites", "").split():
                    entries.append((uri, suite, fields.get("components", "").split()))
    return entries


def sources(suite, etc="/etc/apt"):
    """This machine's entries for SUITE and SUITE-something (updates, security)."""
    return [(u, s, c) for u, s, c in apt_entries(etc) if s == suite or s.startswith(suite + "-")]


def mirror(suite, etc="/etc/apt"):
    for uri, s, _ in apt_entries(etc):
        if s == suite:
            return uri
    raise LookupError(f"no `deb` source for {suite} in {etc}/sources.list or {etc}/sources.list.d/")


def main(argv):
    what, arg = argv[1], argv[2]
    try:
        if what == "steps":
            for kind, value in steps(open(arg).read()):
                value = shlex.join(value) if kind == "cmd" else value
                if "\t" in value or "\n" in value:
                    raise DockerfileError(f"{kind} {value!r}: tabs and newlines are not carried out by the CI path")
                print(f"{kind}\t{value}")
        elif what == "context":
            sys.stdout.write("".join(p + "\0" for p in context(arg)))
        elif what == "mirror":
            print(mirror(arg))
        elif what == "sources":
            for uri, suite, components in sources(arg):
                print("deb", uri, suite, *(components or ["main"]))
        else:
            raise SystemExit(f"unknown request {what!r}\n{__doc__}")
    except (DockerfileError, LookupError) as err:
        print(f"[.ci/image.py] {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
