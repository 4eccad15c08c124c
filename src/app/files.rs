//! The workbench's own file dialog (egui, so it works the same on every platform and under
//! Xvfb): browse folders, pick a preset, glTF or HDRI to open, or name a preset to save as.

use std::path::{Path, PathBuf};

/// What the dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// A preset (opens), a glTF (joins the scene) or an HDRI (lights it).
    Open,
    /// Where to save the preset.
    SaveAs,
}

/// What the user did this frame.
#[derive(Debug, PartialEq)]
pub enum Outcome {
    Open,
    Cancelled,
    Picked(PathBuf),
}

/// The extensions the Open dialog lists (folders are always listed).
pub const OPENABLE: &[&str] = &["ron", "gltf", "glb", "hdr", "exr"];

pub struct FileDialog {
    pub purpose: Purpose,
    dir: PathBuf,
    /// The file name field: the selected entry, or what is typed.
    name: String,
    /// Folders then files, each sorted by name.
    entries: Vec<(String, bool)>,
    error: Option<String>,
}

impl FileDialog {
    /// A dialog in the folder of `current` (the preset's path), with its name filled in for Save as.
    pub fn new(purpose: Purpose, current: &Path) -> FileDialog {
        let dir = current.parent().filter(|d| d.is_dir()).map(Path::to_path_buf).unwrap_or_else(|| std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")));
        let dir = dir.canonicalize().unwrap_or(dir);
        let name = if purpose == Purpose::SaveAs { current.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default() } else { String::new() };
        let mut d = FileDialog { purpose, dir, name, entries: Vec::new(), error: None };
        d.refresh();
        d
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Lists the folder again (a folder that cannot be read says why and lists nothing).
    fn refresh(&mut self) {
        self.entries.clear();
        self.error = None;
        let listed = |ext: Option<&str>| match self.purpose {
            Purpose::Open => ext.is_some_and(|e| OPENABLE.contains(&e.to_ascii_lowercase().as_str())),
            Purpose::SaveAs => ext.is_some_and(|e| e.eq_ignore_ascii_case("ron")),
        };
        match std::fs::read_dir(&self.dir) {
            Ok(rd) => {
                for e in rd.flatten() {
                    let name = e.file_name().to_string_lossy().into_owned();
                    if name.starts_with('.') {
                        continue;
                    }
                    let is_dir = e.path().is_dir();
                    if is_dir || listed(e.path().extension().and_then(|x| x.to_str())) {
                        self.entries.push((name, is_dir));
                    }
                }
            }
            Err(e) => self.error = Some(format!("{}: {e}", self.dir.display())),
        }
        self.entries.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.to_lowercase().cmp(&b.0.to_lowercase())));
    }

    /// Goes into folder `name` of the current one (`..` goes up).
    pub fn enter(&mut self, name: &str) {
        let next = if name == ".." { self.dir.parent().map(Path::to_path_buf) } else { Some(self.dir.join(name)) };
        if let Some(d) = next.filter(|d| d.is_dir()) {
            self.dir = d;
            self.refresh();
        }
    }

    /// The path the dialog would answer now: the name field in the folder (a name typed as a
    /// path is taken as one; Save as adds `.ron` when it has no extension).
    pub fn chosen(&self) -> Option<PathBuf> {
        let name = self.name.trim();
        if name.is_empty() {
            return None;
        }
        let mut p = if Path::new(name).is_absolute() { PathBuf::from(name) } else { self.dir.join(name) };
        if self.purpose == Purpose::SaveAs && p.extension().is_none() {
            p.set_extension("ron");
        }
        Some(p)
    }

    pub fn set_name(&mut self, name: &str) {
        self.name = name.to_owned();
    }

    /// Draws the dialog as a window.
    pub fn show(&mut self, ctx: &egui::Context) -> Outcome {
        let title = match self.purpose {
            Purpose::Open => "Open a preset, glTF or HDRI",
            Purpose::SaveAs => "Save the preset as",
        };
        let mut outcome = Outcome::Open;
        let mut enter = None;
        let mut open = true;
        egui::Window::new(title).id(egui::Id::unique("file_dialog")).open(&mut open).collapsible(false).default_size([520.0, 420.0]).show(ctx, |ui| {
            ui.horizontal(|ui| {
                if ui.button("up").on_hover_text("The parent folder.").clicked() {
                    enter = Some("..".to_owned());
                }
                ui.monospace(self.dir.display().to_string());
            });
            if let Some(e) = &self.error {
                ui.colored_label(egui::Color32::LIGHT_RED, e);
            }
            ui.separator();
            egui::ScrollArea::vertical().max_height(300.0).auto_shrink([false, false]).show(ui, |ui| {
                for (name, is_dir) in &self.entries {
                    let label = if *is_dir { format!("{name}/") } else { name.clone() };
                    let r = ui.selectable_label(!*is_dir && self.name == *name, label);
                    if *is_dir && r.clicked() {
                        enter = Some(name.clone());
                    } else if r.double_clicked() {
                        self.name = name.clone();
                        outcome = self.chosen().map_or(Outcome::Open, Outcome::Picked);
                    } else if r.clicked() {
                        self.name = name.clone();
                    }
                }
            });
            ui.separator();
            ui.horizontal(|ui| {
                ui.label("name");
                let r = ui.add(egui::TextEdit::singleline(&mut self.name).desired_width(300.0));
                let typed_enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                let chosen = self.chosen();
                // Saving over another file says so on the button.
                let verb = match self.purpose {
                    Purpose::Open => "Open",
                    Purpose::SaveAs if chosen.as_ref().is_some_and(|p| p.exists()) => "Replace",
                    Purpose::SaveAs => "Save as",
                };
                let valid = chosen.as_ref().is_some_and(|p| self.purpose == Purpose::SaveAs || p.is_file());
                if (ui.add_enabled(valid, egui::Button::new(verb)).clicked() || (typed_enter && valid)) && let Some(p) = chosen {
                    outcome = Outcome::Picked(p);
                }
                if ui.button("Cancel").clicked() {
                    outcome = Outcome::Cancelled;
                }
            });
        });
        if let Some(name) = enter {
            self.enter(&name);
        }
        if !open {
            outcome = Outcome::Cancelled;
        }
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_folders_first_then_what_it_can_open_and_adds_ron_to_a_save_name() {
        let dir = tempfile::tempdir().expect("tmp");
        for f in ["b.ron", "a.glb", "notes.txt", "sky.EXR", ".hidden.ron"] {
            std::fs::write(dir.path().join(f), "").expect("write");
        }
        std::fs::create_dir(dir.path().join("assets")).expect("mkdir");
        let d = FileDialog::new(Purpose::Open, &dir.path().join("b.ron"));
        let names: Vec<&str> = d.entries.iter().map(|e| e.0.as_str()).collect();
        assert_eq!(names, ["assets", "a.glb", "b.ron", "sky.EXR"]);
        let mut s = FileDialog::new(Purpose::SaveAs, &dir.path().join("b.ron"));
        assert_eq!(s.entries.iter().map(|e| e.0.as_str()).collect::<Vec<_>>(), ["assets", "b.ron"]);
        s.set_name("night");
        assert_eq!(s.chosen().expect("path").file_name().and_then(|n| n.to_str()), Some("night.ron"));
        s.enter("assets");
        assert!(s.dir().ends_with("assets"));
        s.enter("..");
        assert_eq!(s.dir(), dir.path().canonicalize().expect("canon"));
    }
}
