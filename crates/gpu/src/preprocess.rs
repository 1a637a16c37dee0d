//! The `#import` preprocessor, shared by `build.rs` (which validates every kernel with naga)
//! and `shaders.rs` (which assembles them at run time), so both see the same text.
//!
//! A line `#import shared/NAME.wgsl` is replaced by that file, itself preprocessed, once per
//! kernel: a second import of the same file is dropped, so shared files may import each other
//! freely.

/// `text` with its `#import` lines replaced by the files `file` returns, appended to `out`.
/// `imported` lists the files already in (and gains each one imported here); a kernel
/// starts with it empty, or with the files a generated text stands in for.
pub fn expand_text<'a>(
    text: &str,
    file: &dyn Fn(&str) -> &'a str,
    imported: &mut Vec<String>,
    out: &mut String,
) {
    for line in text.lines() {
        match line.trim().strip_prefix("#import ") {
            Some(dep) => {
                let dep = dep.trim();
                if !imported.iter().any(|p| p == dep) {
                    imported.push(dep.to_owned());
                    expand_text(file(dep), file, imported, out);
                }
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
}
