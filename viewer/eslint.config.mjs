// ESLint (flat config) for the viewer's own code: the page script (a browser script, uPlot a global) and
// the browser test (Node). `ctest -R viewer_lint` runs it; npm's eslint from viewer/package.json.
import js from '@eslint/js';

const browser = {
  window: 'readonly', document: 'readonly', performance: 'readonly', requestAnimationFrame: 'readonly',
  ResizeObserver: 'readonly', Option: 'readonly', atob: 'readonly', setTimeout: 'readonly', uPlot: 'readonly',
  console: 'readonly', Image: 'readonly', URLSearchParams: 'readonly',
};
const node = { process: 'readonly', console: 'readonly', setTimeout: 'readonly', URL: 'readonly', Buffer: 'readonly' };
const rules = {
  'no-var': 'error',
  'prefer-const': 'error',
  eqeqeq: 'error',
  'no-implicit-globals': 'error',
  'no-shadow': 'error',
  'no-unused-vars': ['error', { args: 'none' }],
  'no-console': 'off',
};

export default [
  js.configs.recommended,
  { files: ['src/**/*.js'], languageOptions: { ecmaVersion: 2022, sourceType: 'script', globals: browser }, rules },
  { files: ['test/**/*.mjs', 'eslint.config.mjs'], languageOptions: { ecmaVersion: 2022, sourceType: 'module', globals: { ...node, ...browser } }, rules },
];
