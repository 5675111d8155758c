// Light or dark: the system's choice (prefers-color-scheme) until the reader picks one
// with the header's toggle; the pick is kept in localStorage (index.html applies it
// before the first paint). Charts read their colours from the CSS variables, so they are
// redrawn when the theme changes (onChange).
const KEY = 'heatmpc.theme';
const $ = (id) => document.getElementById(id);
const media = window.matchMedia('(prefers-color-scheme: dark)');

export function isDark() {
  const chosen = document.documentElement.dataset.theme;
  return chosen ? chosen === 'dark' : media.matches;
}

// A colour of the theme in force (a CSS custom property of :root).
export function themeColor(name, fallback) {
  const v = getComputedStyle(document.documentElement).getPropertyValue(name).trim();
  return v || fallback;
}

export function setUpTheme(onChange) {
  const button = $('theme-toggle');
  const label = () => {
    const dark = isDark();
    button.textContent = dark ? 'Light' : 'Dark';
    button.setAttribute('aria-pressed', String(dark));
    button.title = dark ? 'Use the light theme' : 'Use the dark theme';
  };
  label();
  button.addEventListener('click', () => {
    const next = isDark() ? 'light' : 'dark';
    document.documentElement.dataset.theme = next;
    try { localStorage.setItem(KEY, next); } catch { /* storage disabled: for this page only */ }
    label();
    onChange();
  });
  media.addEventListener('change', () => { label(); onChange(); });
}
