// The TextMate grammar on every shipped example and every fixture that is valid .gis: no
// character is marked invalid, none is left without a scope of its own (everything that is
// not a space is a keyword, a name, a number, punctuation, a string or a comment), and the
// language's statement keywords are highlighted as keywords wherever a statement starts.
"use strict";

const fs = require("fs");
const path = require("path");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const here = __dirname;
const root = path.resolve(here, "..", "..", "..");
const grammarPath = path.resolve(here, "..", "syntaxes", "gis.tmLanguage.json");
const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm")).buffer;

const STATEMENT = /^\s*(scenario|robot|human|room|item|tool|durations|travel|action|process|execution)\b/;

function files() {
  const out = [];
  const dirs = [path.join(root, "examples"), path.join(root, "tests", "parse", "fixtures", "good"),
                path.join(root, "tests", "parse", "fixtures", "warn")];
  for (const dir of dirs) {
    if (!fs.existsSync(dir)) continue;
    for (const name of fs.readdirSync(dir).sort()) {
      if (name.endsWith(".gis")) out.push(path.join(dir, name));
    }
  }
  return out;
}

async function main() {
  await oniguruma.loadWASM(wasm);
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scopeName) =>
      scopeName === "source.gis"
        ? vsctm.parseRawGrammar(fs.readFileSync(grammarPath, "utf8"), grammarPath)
        : null,
  });
  const grammar = await registry.loadGrammar("source.gis");
  const problems = [];
  const checked = files();
  for (const file of checked) {
    const rel = path.relative(root, file);
    let stack = vsctm.INITIAL;
    const lines = fs.readFileSync(file, "utf8").split(/\r?\n/);
    lines.forEach((line, k) => {
      const result = grammar.tokenizeLine(line, stack);
      stack = result.ruleStack;
      for (const token of result.tokens) {
        const text = line.slice(token.startIndex, token.endIndex);
        const where = `${rel}:${k + 1}:${token.startIndex + 1}`;
        if (token.scopes.some((s) => s.startsWith("invalid"))) {
          problems.push(`${where}: \`${text}\` is marked invalid`);
        } else if (text.trim() && token.scopes.length === 1 + token.scopes.filter((s) => s.startsWith("meta.")).length) {
          problems.push(`${where}: \`${text}\` has no scope (${token.scopes.join(" ")})`);
        }
      }
      const head = STATEMENT.exec(line);
      if (head) {
        const at = line.indexOf(head[1]);
        const token = result.tokens.find((t) => t.startIndex <= at && at < t.endIndex);
        const scopes = token ? token.scopes.join(" ") : "";
        if (!/\b(keyword|storage)\./.test(scopes)) {
          problems.push(`${rel}:${k + 1}: \`${head[1]}\` is not highlighted as a keyword (${scopes})`);
        }
      }
    });
  }
  if (problems.length) {
    console.error(problems.join("\n"));
    console.error(`examples: ${problems.length} problem(s) in ${checked.length} files`);
    process.exit(1);
  }
  console.log(`examples: ${checked.length} files highlighted without an invalid or unscoped token`);
}

main().catch((err) => {
  console.error(err);
  process.exit(1);
});
