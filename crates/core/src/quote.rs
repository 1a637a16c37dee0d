//! Input quoted in messages, made safe for a terminal: an equation, a TOML key or a file
//! name may hold control characters (an `ESC ] 0 ;` sequence sets a terminal's title, BS
//! and CR rewrite what was printed) and may be megabytes long.

/// The longest quotation a message carries, in characters; longer ones keep their start
/// and end.
pub const MAX_QUOTED_CHARS: usize = 200;

/// The longest message of an error that quotes input, in characters.
pub const MAX_MESSAGE_CHARS: usize = 400;

/// `text` with every control character escaped as Rust writes it (`\u{1b}`, `\0`, `\n`) and,
/// past `max_chars` characters, its middle left out (`…[N characters]…`).
pub fn for_terminal(text: &str, max_chars: usize) -> String {
    let escaped: String = text
        .chars()
        .flat_map(|c| {
            let e: Vec<char> = if c.is_control() {
                c.escape_debug().collect()
            } else {
                vec![c]
            };
            e
        })
        .collect();
    let count = escaped.chars().count();
    if count <= max_chars {
        return escaped;
    }
    let head = max_chars * 2 / 3;
    let tail = max_chars - head;
    let start: String = escaped.chars().take(head).collect();
    let end: String = escaped.chars().skip(count - tail).collect();
    format!("{start}…[{} characters]…{end}", count - head - tail)
}

/// [`for_terminal`] at [`MAX_MESSAGE_CHARS`]: an error message that quotes input.
pub fn message(text: &str) -> String {
    for_terminal(text, MAX_MESSAGE_CHARS)
}

/// [`for_terminal`] at [`MAX_QUOTED_CHARS`].
pub fn quoted(text: &str) -> String {
    for_terminal(text, MAX_QUOTED_CHARS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_long_text_shortened() {
        assert_eq!(
            quoted("a\u{1b}]0;title\u{7}b\0\u{8}"),
            "a\\u{1b}]0;title\\u{7}b\\0\\u{8}"
        );
        assert_eq!(quoted("x^2 + y^2 – 1 ∎"), "x^2 + y^2 – 1 ∎");
        let long = "k".repeat(5_000_000);
        let q = quoted(&long);
        assert!(q.chars().count() < MAX_QUOTED_CHARS + 40, "{}", q.len());
        assert!(q.contains("…[4999800 characters]…"), "{q}");
        assert!(!quoted("\u{1b}[2J\r\n").chars().any(char::is_control));
    }
}
