//! What the synthetic speakers say: GRID's six-word commands, or varied English sentences.
//!
//! GRID's grammar has 51 words, so its bilabials come in a handful of words ("bin", "blue",
//! "by", "place", "please") at fixed places in the sentence. A network trained on it can learn
//! those words rather than what a lip closure sounds like, and then misses the closures of
//! real speech (see `docs/training.md`, "Varied text"). [`Text::Varied`] draws sentences from a
//! small grammar of everyday English instead: 13 sentence patterns over about 330 common words,
//! chosen so that every phone of the inventory occurs and p, b and m occur at the start, middle
//! and end of words, in clusters and across word boundaries; commas give the pauses of
//! running speech. [`Text::Mixed`] alternates the two.

use super::rng::Rng;

/// Which sentences the speakers say.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Text {
    /// GRID's grammar: command, colour, preposition, letter, digit, adverb.
    #[default]
    Grid,
    /// Varied everyday English sentences (see the module docs).
    Varied,
    /// Even utterances GRID's grammar, odd ones varied sentences.
    Mixed,
}

/// GRID's grammar.
const COMMANDS: [&str; 4] = ["bin", "lay", "place", "set"];
const COLOURS: [&str; 4] = ["blue", "green", "red", "white"];
const PREPOSITIONS: [&str; 4] = ["at", "by", "in", "with"];
const LETTERS: &str = "abcdefghijklmnopqrstuvxyz"; // no w
const DIGITS: [&str; 10] = [
    "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
];
const ADVERBS: [&str; 4] = ["again", "now", "please", "soon"];

/// A sentence to say: its words, what the synthesiser is given, and a file name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sentence {
    /// The words, lower case, without punctuation.
    pub words: Vec<String>,
    /// What the synthesiser is asked to say.
    pub text: String,
    /// File name: GRID's (the words' initials, the digit as a number, `bbaf2n`) or, for a
    /// varied sentence, `t` and a number.
    pub id: String,
}

impl Sentence {
    /// A random GRID sentence.
    pub fn grid(rng: &mut Rng) -> Sentence {
        let letter = LETTERS.as_bytes()[rng.below(LETTERS.len())] as char;
        let digit = rng.below(10);
        let words = vec![
            COMMANDS[rng.below(4)].to_owned(),
            COLOURS[rng.below(4)].to_owned(),
            PREPOSITIONS[rng.below(4)].to_owned(),
            letter.to_string(),
            DIGITS[digit].to_owned(),
            ADVERBS[rng.below(4)].to_owned(),
        ];
        let id: String = [
            &words[0][..1],
            &words[1][..1],
            &words[2][..1],
            &words[3],
            &digit.to_string(),
            &words[5][..1],
        ]
        .concat();
        // The letter in capitals, so that it is spoken as a letter.
        let mut said = words.clone();
        said[3] = said[3].to_uppercase();
        Sentence {
            text: said.join(" "),
            words,
            id,
        }
    }

    /// A random varied sentence, named `t{number}`.
    pub fn varied(rng: &mut Rng, number: usize) -> Sentence {
        let pattern = PATTERNS[rng.below(PATTERNS.len())];
        let mut text = String::new();
        for token in pattern.split(' ') {
            let (slot, tail) = token
                .find(|c: char| !c.is_ascii_alphabetic() && c != '\'')
                .map_or((token, ""), |i| token.split_at(i));
            let word = match slot {
                "N" => pick(rng, NOUNS),
                "A" => pick(rng, ADJECTIVES),
                "V" => pick(rng, VERBS).0,
                "P" => pick(rng, VERBS).1,
                "M" => pick(rng, NAMES),
                "T" => pick(rng, TIMES),
                "R" => pick(rng, PLACES),
                "B" => pick(rng, ADVERBS_VARIED),
                "Q" => pick(rng, COUNTS),
                "S" => pick(rng, PLURALS),
                w => w,
            };
            if !text.is_empty() {
                text.push(' ');
            }
            text.push_str(word);
            text.push_str(tail);
        }
        let mut chars = text.chars();
        let text = chars.next().map_or(String::new(), |c| {
            c.to_uppercase().chain(chars).collect::<String>()
        });
        let words = text
            .split(|c: char| !c.is_ascii_alphabetic() && c != '\'')
            .filter(|w| !w.is_empty())
            .map(str::to_lowercase)
            .collect();
        Sentence {
            words,
            text,
            id: format!("t{number:04}"),
        }
    }

    /// Utterance `u` of a speaker for `kind`.
    pub fn random(kind: Text, rng: &mut Rng, u: usize) -> Sentence {
        match kind {
            Text::Grid => Sentence::grid(rng),
            Text::Varied => Sentence::varied(rng, u),
            Text::Mixed if u.is_multiple_of(2) => Sentence::grid(rng),
            Text::Mixed => Sentence::varied(rng, u),
        }
    }
}

fn pick<T: Copy>(rng: &mut Rng, list: &[T]) -> T {
    list[rng.below(list.len())]
}

/// Sentence patterns: `N` noun, `S` plural noun, `A` adjective, `V` verb, `P` its past tense,
/// `M` name, `T` time, `R` place phrase, `B` adverb, `Q` count; other words are said as written.
const PATTERNS: [&str; 13] = [
    "the A N P R T.",
    "M P the A N R.",
    "please V the N R, and then V the A N.",
    "did M really V the N T?",
    "we should V the A N, before M P it.",
    "Q A S were P R T.",
    "my N is A, but the N is A.",
    "M and M P a A N T.",
    "it was A and A, when the N P R.",
    "why would anyone V a A N B?",
    "I remember the N, the A N, and the N.",
    "maybe we can V the S B, or V them T.",
    "the S P B, and M P the N.",
];

const NOUNS: &[&str] = &[
    "map", "lamp", "apple", "paper", "bottle", "window", "table", "camera", "pocket", "rabbit",
    "basket", "bridge", "market", "mountain", "summer", "number", "problem", "plan", "park",
    "boat", "bag", "book", "room", "home", "name", "family", "morning", "moment", "pepper",
    "hammer", "button", "piano", "tomato", "umbrella", "garden", "kitchen", "river", "letter",
    "doctor", "music", "picture", "puppy", "cup", "soup", "pipe", "rope", "tub", "web", "drum",
    "farm", "storm", "bubble", "ribbon", "cabin", "movie", "phone", "office", "forest", "village",
    "shadow", "season", "door", "house", "car", "city", "story", "water", "street", "teacher",
    "child", "dog", "cat", "road", "light", "sky", "train", "chair", "glass", "cake", "cloud",
    "sugar", "shoe", "judge", "cheese", "voice", "weather", "fire", "night", "key", "ship", "boy",
    "toy", "thumb", "lamb", "comb", "plum", "problem", "blanket", "pumpkin", "pillow", "bench",
    "jumper", "timber", "engine", "yard", "wheel", "fence", "thought", "treasure", "garage",
    "question", "answer", "computer", "birthday", "bathtub", "shampoo",
];

const PLURALS: &[&str] = &[
    "maps",
    "lamps",
    "apples",
    "papers",
    "bottles",
    "windows",
    "tables",
    "pockets",
    "rabbits",
    "baskets",
    "bridges",
    "boats",
    "bags",
    "books",
    "rooms",
    "plums",
    "pipes",
    "ropes",
    "drums",
    "ribbons",
    "movies",
    "phones",
    "doors",
    "houses",
    "cars",
    "stories",
    "streets",
    "dogs",
    "cats",
    "chairs",
    "glasses",
    "cakes",
    "clouds",
    "shoes",
    "toys",
    "keys",
    "ships",
    "pumpkins",
    "pillows",
    "benches",
    "wheels",
    "fences",
    "questions",
    "computers",
    "boxes",
    "members",
];

const ADJECTIVES: &[&str] = &[
    "big", "small", "bright", "purple", "simple", "empty", "happy", "quiet", "warm", "cold",
    "heavy", "gentle", "humble", "plain", "rubber", "broken", "brown", "old", "new", "green",
    "careful", "famous", "strange", "tiny", "busy", "sharp", "smooth", "wet", "dry", "soft",
    "loud", "thick", "thin", "rough", "lovely", "pale", "bumpy", "damp", "proper", "modern",
    "yellow", "orange", "usual", "pleasant", "cheap", "boring", "tough", "shiny",
];

/// A verb and its past tense.
const VERBS: &[(&str, &str)] = &[
    ("open", "opened"),
    ("bring", "brought"),
    ("buy", "bought"),
    ("pick up", "picked up"),
    ("move", "moved"),
    ("paint", "painted"),
    ("keep", "kept"),
    ("break", "broke"),
    ("build", "built"),
    ("carry", "carried"),
    ("push", "pushed"),
    ("pull", "pulled"),
    ("wrap", "wrapped"),
    ("drop", "dropped"),
    ("grab", "grabbed"),
    ("climb", "climbed"),
    ("watch", "watched"),
    ("fix", "fixed"),
    ("find", "found"),
    ("leave", "left"),
    ("check", "checked"),
    ("borrow", "borrowed"),
    ("remember", "remembered"),
    ("bake", "baked"),
    ("clean", "cleaned"),
    ("throw", "threw"),
    ("measure", "measured"),
    ("follow", "followed"),
    ("show", "showed"),
    ("sell", "sold"),
    ("mop", "mopped"),
    ("rub", "rubbed"),
    ("jump over", "jumped over"),
    ("stop", "stopped"),
    ("hide", "hid"),
    ("wash", "washed"),
    ("choose", "chose"),
    ("enjoy", "enjoyed"),
    ("describe", "described"),
    ("imagine", "imagined"),
];

const NAMES: &[&str] = &[
    "Peter", "Maria", "Bob", "Emma", "Tom", "Pam", "Ben", "Molly", "James", "Sophie", "Paul",
    "Mabel", "Jim", "Amber", "Robert", "Hannah", "David", "Philip", "Olivia", "Simon", "George",
    "Lucy", "Kevin", "Zoe",
];

const TIMES: &[&str] = &[
    "this morning",
    "yesterday",
    "at noon",
    "last summer",
    "before lunch",
    "every day",
    "on Monday",
    "in April",
    "by midnight",
    "after the movie",
    "tomorrow",
    "last week",
    "at seven",
    "in the evening",
    "on the weekend",
    "in September",
    "two days ago",
    "at the same time",
];

const PLACES: &[&str] = &[
    "behind the house",
    "beside the pool",
    "under the bed",
    "above the fireplace",
    "near the bus stop",
    "past the museum",
    "from the shop",
    "into the basement",
    "on top of the cupboard",
    "in the bathroom",
    "by the harbour",
    "at the bottom of the steps",
    "next to the window",
    "outside the school",
    "across the bridge",
];

const ADVERBS_VARIED: &[&str] = &[
    "slowly",
    "quickly",
    "perhaps",
    "twice",
    "again",
    "properly",
    "gently",
    "probably",
    "very carefully",
    "somehow",
    "at once",
    "by mistake",
];

const COUNTS: &[&str] = &[
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "nine",
    "ten",
    "twelve",
    "many",
    "some",
    "most of the",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_sentences_keep_grids_shape() {
        let mut rng = Rng::new(3);
        for _ in 0..50 {
            let s = Sentence::grid(&mut rng);
            assert_eq!(s.words.len(), 6);
            assert_eq!(s.id.len(), 6);
            assert_eq!(s.text.to_lowercase(), s.words.join(" "));
        }
    }

    #[test]
    fn varied_sentences_fill_every_slot_and_vary() {
        let mut rng = Rng::new(7);
        let mut seen = std::collections::BTreeSet::new();
        for u in 0..200 {
            let s = Sentence::varied(&mut rng, u);
            assert_eq!(s.id, format!("t{u:04}"));
            // No slot letter survives (names are capitalised words, slots single letters).
            for w in s.text.split(' ') {
                let bare = w.trim_matches(|c: char| !c.is_ascii_alphabetic());
                assert!(
                    bare.len() != 1 || bare == "I" || bare == "a",
                    "slot left in {:?}",
                    s.text
                );
            }
            assert!(s.text.chars().next().is_some_and(char::is_uppercase));
            assert!(s.words.len() >= 6, "{:?}", s.words);
            seen.insert(s.text);
        }
        assert!(seen.len() > 190, "only {} distinct of 200", seen.len());
    }

    #[test]
    fn varied_text_puts_bilabials_in_many_words() {
        // The point of the varied text: p, b and m in many different words.
        let mut rng = Rng::new(11);
        let mut words = std::collections::BTreeSet::new();
        for u in 0..400 {
            for w in Sentence::varied(&mut rng, u).words {
                if w.contains(['p', 'b', 'm']) {
                    words.insert(w);
                }
            }
        }
        assert!(words.len() > 150, "{} words with p, b or m", words.len());
    }

    #[test]
    fn mixed_alternates() {
        let mut rng = Rng::new(1);
        assert_eq!(Sentence::random(Text::Mixed, &mut rng, 0).words.len(), 6);
        assert!(
            Sentence::random(Text::Mixed, &mut rng, 1)
                .id
                .starts_with('t')
        );
    }
}
